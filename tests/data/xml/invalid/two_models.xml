<!-- error: Only a single node <TreeNodesModel> is supported -->
<root BTCPP_format="4">
  <BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>
  <TreeNodesModel/>
  <TreeNodesModel/>
</root>
