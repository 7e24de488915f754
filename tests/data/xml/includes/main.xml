<root BTCPP_format="4" main_tree_to_execute="Main">
  <include path="sub/a.xml"/>
  <include path="common.xml"/>
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="A"/>
      <SubTree ID="Common"/>
    </Sequence>
  </BehaviorTree>
</root>
