<root main_tree_to_execute="T">
  <BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>
</root>
