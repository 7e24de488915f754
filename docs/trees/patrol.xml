<root BTCPP_format="4" main_tree_to_execute="Patrol">
  <BehaviorTree ID="Patrol">
    <Sequence name="patrol">
      <Script code="speed := 0.8; retries := 0"/>
      <RetryUntilSuccessful num_attempts="3">
        <MoveTo goal="{waypoint}" speed="{speed}" _onFailure="retries += 1"/>
      </RetryUntilSuccessful>
      <Fallback name="dock_or_wait">
        <BatteryLow _skipIf="retries &gt; 2"/>
        <Sleep msec="500"/>
      </Fallback>
      <SubTree ID="Dock" station="{waypoint}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock">
    <ReactiveSequence>
      <BatteryLow/>
      <MoveTo goal="{station}" speed="0.3"/>
    </ReactiveSequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="MoveTo">
      <input_port name="goal"/>
      <input_port name="speed" type="double"/>
    </Action>
    <Condition ID="BatteryLow"/>
    <SubTree ID="Dock"><input_port name="station"/></SubTree>
  </TreeNodesModel>
</root>
