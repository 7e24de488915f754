<!-- error: The tag <BehaviorTree> with ID 'T' must have exactly 1 child (found 2) -->
<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <AlwaysSuccess/>
    <AlwaysFailure/>
  </BehaviorTree>
</root>
