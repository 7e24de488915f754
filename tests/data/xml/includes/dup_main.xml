<root BTCPP_format="4">
  <include path="dup_other.xml"/>
  <BehaviorTree ID="Same">
    <AlwaysSuccess/>
  </BehaviorTree>
</root>
