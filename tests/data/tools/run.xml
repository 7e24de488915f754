<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="n := 3"/>
      <Wait seconds="0.05"/>
      <SubTree ID="Sub" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Parallel success_count="2"><Wait name="a" seconds="0.05"/><Wait name="b" seconds="0.1"/></Parallel>
  </BehaviorTree>
  <BehaviorTree ID="Fails"><Sequence><Wait seconds="0.01"/><AlwaysFailure/></Sequence></BehaviorTree>
  <BehaviorTree ID="Skips"><AlwaysSuccess _skipIf="true"/></BehaviorTree>
  <BehaviorTree ID="Raises"><Boom/></BehaviorTree>
</root>
