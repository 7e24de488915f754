<?xml version="1.0" encoding="UTF-8"?>
<!-- A navigate-to-pose tree in the style of Nav2's default behavior trees, on stock BT.CPP
     nodes: RetryUntilSuccessful for Nav2's RecoveryNode, ReactiveSequence for its
     PipelineSequence, a recovery SubTree with remapped ports, error codes set by
     post-conditions. -->
<root BTCPP_format="4" main_tree_to_execute="NavigateToPose">
  <BehaviorTree ID="NavigateToPose">
    <RetryUntilSuccessful num_attempts="4" name="NavigateRecovery">
      <Fallback name="NavigateOrRecover">
        <ReactiveSequence name="NavigateWithReplanning">
          <Fallback name="Replan">
            <Sequence name="KeepPath">
              <IsPathValid name="path_valid"/>
              <Inverter>
                <GoalUpdated name="goal_updated"/>
              </Inverter>
            </Sequence>
            <RetryUntilSuccessful num_attempts="2" name="ComputePathToPose">
              <Fallback>
                <ComputePathToPose name="planner"
                                   _onSuccess="plans := plans + 1"
                                   _onFailure="error_code := 201"/>
                <ForceFailure>
                  <ClearGlobalCostmap name="clear_global"/>
                </ForceFailure>
              </Fallback>
            </RetryUntilSuccessful>
          </Fallback>
          <FollowPath name="controller" _onFailure="error_code := 101"
                      _onSuccess="error_code := 0"/>
        </ReactiveSequence>
        <SubTree ID="RecoveryActions" name="recoveries" error="{error_code}"
                 count="{recoveries}"/>
      </Fallback>
    </RetryUntilSuccessful>
  </BehaviorTree>

  <BehaviorTree ID="RecoveryActions">
    <Sequence>
      <Script code="count := count + 1"/>
      <Fallback>
        <Sequence _skipIf="error != 101">
          <ClearLocalCostmap name="clear_local"/>
          <Spin name="spin"/>
        </Sequence>
        <Sequence>
          <Wait name="wait"/>
          <BackUp name="backup" _while="count &lt; 4"/>
        </Sequence>
      </Fallback>
      <AlwaysFailure/>
    </Sequence>
  </BehaviorTree>
</root>
