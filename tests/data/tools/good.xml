<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="mission">
      <Script code="goal := 3"/>
      <Wait seconds="0.05" _skipIf="goal == 0"/>
      <Fallback>
        <Measure distance="{distance}"/>
        <AlwaysFailure/>
      </Fallback>
      <SubTree ID="Dock" station="{goal}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock">
    <Wait seconds="0.05" _onSuccess="docked := true"/>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Wait"><input_port name="seconds" type="double"/></Action>
    <Action ID="Measure"><output_port name="distance" type="double"/></Action>
    <SubTree ID="Dock"><input_port name="station"/></SubTree>
  </TreeNodesModel>
</root>
