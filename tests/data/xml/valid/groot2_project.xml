<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="root_sequence">
      <Script code="door_open:=false"/>
      <Fallback>
        <Action ID="OpenDoor" name="open" door="{door}"/>
        <RetryUntilSuccessful num_attempts="3">
          <PickLock/>
        </RetryUntilSuccessful>
      </Fallback>
      <SubTree ID="PassDoor" target="{door}" _autoremap="false"/>
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="PassDoor">
    <Sequence>
      <Condition ID="IsDoorOpen" door="{target}"/>
      <PassThroughDoor/>
    </Sequence>
  </BehaviorTree>

  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Action ID="OpenDoor">
      <input_port name="door" type="std::string">the door to open</input_port>
      <description>Opens a door</description>
    </Action>
    <Condition ID="IsDoorOpen">
      <input_port name="door"/>
    </Condition>
    <Action ID="PickLock"/>
    <Action ID="PassThroughDoor"/>
    <SubTree ID="PassDoor">
      <input_port name="target" default="{door}">which door</input_port>
      <output_port name="result" description="what happened"/>
      <inout_port name="counter" default="7"/>
    </SubTree>
  </TreeNodesModel>
</root>
