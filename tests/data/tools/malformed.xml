<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
  </BehaviorTree>
</root>
