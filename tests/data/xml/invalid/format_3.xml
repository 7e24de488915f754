<!-- error: Unsupported BTCPP_format="3" -->
<root BTCPP_format="3">
  <BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>
</root>
