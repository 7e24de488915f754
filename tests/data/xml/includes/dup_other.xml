<root BTCPP_format="4">
  <BehaviorTree ID="Same"><AlwaysFailure/></BehaviorTree>
</root>
