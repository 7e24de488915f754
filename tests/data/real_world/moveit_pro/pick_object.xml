<?xml version="1.0" encoding="UTF-8"?>
<!-- A MoveIt Pro style objective: its tree ID is its display name, with spaces, and it calls
     other objectives as SubTrees by their display names. -->
<root BTCPP_format="4" main_tree_to_execute="Pick Object">
  <BehaviorTree ID="Pick Object" _description="Pick the detected object from the table"
                _favorite="true">
    <Control ID="Sequence" name="TopLevelSequence">
      <SubTree ID="Open Gripper" _collapsed="true"/>
      <SubTree ID="Look at Table" _collapsed="true" views="{views}"/>
      <Decorator ID="RetryUntilSuccessful" num_attempts="3">
        <Control ID="Sequence">
          <Action ID="DetectObject" name="detect"/>
          <Action ID="PlanGrasp" name="plan" _onSuccess="grasps := grasps + 1"/>
        </Control>
      </Decorator>
      <Action ID="ExecuteTrajectory" name="approach"/>
      <SubTree ID="Close Gripper" _collapsed="true"/>
      <Action ID="Script" code="picked := views > 0 && grasps > 0"/>
    </Control>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Pick Object">
      <MetadataFields>
        <Metadata subcategory="Application - Basic Examples"/>
        <Metadata runnable="true"/>
      </MetadataFields>
    </SubTree>
  </TreeNodesModel>
</root>
