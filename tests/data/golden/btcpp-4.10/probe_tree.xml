<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="root_seq">
      <Script code="counter:=0; value:=3; flag:=true; ratio:=0.5; label:='hi'"/>
      <MyAction name="act" ticks="2" msg="{out_msg}" pose="{pose}" _onSuccess="counter+=1"/>
      <SubTree ID="Child" name="child_named" value="{counter}"/>
      <SubTree ID="Child" _autoremap="true"/>
      <Fallback>
        <Inverter>
          <AlwaysSuccess/>
        </Inverter>
        <AlwaysSuccess name="fb_ok" _skipIf="counter > 100"/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <Sequence>
      <ScriptCondition code="value >= 0"/>
      <AlwaysSuccess name="child_ok"/>
    </Sequence>
  </BehaviorTree>
</root>
