<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Open Gripper">
  <BehaviorTree ID="Open Gripper" _description="Open the gripper" _subtreeOnly="true">
    <Control ID="Sequence" name="TopLevelSequence">
      <Action ID="MoveGripper" name="open_fingers"/>
    </Control>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Open Gripper">
      <MetadataFields>
        <Metadata subcategory="Grasping"/>
        <Metadata runnable="false"/>
      </MetadataFields>
    </SubTree>
  </TreeNodesModel>
</root>
