<!-- error: <SubTree> with ID 'S' should not have any child -->
<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <SubTree ID="S"><AlwaysSuccess/></SubTree>
  </BehaviorTree>
  <BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>
</root>
