<root BTCPP_format="4" main_tree_to_execute="Ignored">
  <include path="nested/deep.xml"/>
  <BehaviorTree ID="A">
    <SubTree ID="Deep"/>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Deep">
      <input_port name="speed" default="1.5"/>
    </SubTree>
  </TreeNodesModel>
</root>
