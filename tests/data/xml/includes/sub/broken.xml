<root BTCPP_format="4">
  <BehaviorTree ID="Broken">
    <AlwaysSuccess>
  </BehaviorTree>
</root>
