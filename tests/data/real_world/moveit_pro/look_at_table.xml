<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Look at Table">
  <BehaviorTree ID="Look at Table" _description="Move to the table view and take a snapshot">
    <Control ID="Sequence" name="TopLevelSequence">
      <Action ID="MoveToWaypoint" name="to_table_view"/>
      <Action ID="TakeSnapshot" name="snapshot" _onSuccess="views := views + 1"/>
    </Control>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Look at Table">
      <input_port name="views" default="{views}"/>
    </SubTree>
  </TreeNodesModel>
</root>
