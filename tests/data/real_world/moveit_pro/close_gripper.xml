<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Close Gripper">
  <BehaviorTree ID="Close Gripper" _description="Close the gripper" _subtreeOnly="true">
    <Control ID="Sequence" name="TopLevelSequence">
      <Action ID="MoveGripper" name="close_fingers"/>
    </Control>
  </BehaviorTree>
</root>
