<root BTCPP_format="4">
  <BehaviorTree ID="Deep">
    <AlwaysSuccess/>
  </BehaviorTree>
</root>
