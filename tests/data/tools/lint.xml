<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="goal := 3"/>
      <Wait seconds="0.1" _skipIf="armed = true"/>
      <Move target="{goal}" speed="{speed}"/>
      <Fallback>
        <AlwaysSuccess/>
        <Move target="{goal}"/>
      </Fallback>
      <SubTree ID="Dock" station="{goal}" extra="1"/>
      <SubTree ID="Park" spot="{goal}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock">
    <Move target="{station}"/>
  </BehaviorTree>
  <BehaviorTree ID="Park">
    <Move target="{place}"/>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Wait"><input_port name="seconds"/></Action>
    <Action ID="Move"><input_port name="target"/><input_port name="speed"/></Action>
    <Action ID="Unused"/>
    <SubTree ID="Dock"><input_port name="station"/></SubTree>
  </TreeNodesModel>
</root>
