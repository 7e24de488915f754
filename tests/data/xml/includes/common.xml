<root BTCPP_format="4">
  <!-- reached a second time (a diamond, not a cycle): loaded once -->
  <include path="sub/nested/deep.xml"/>
  <BehaviorTree ID="Common">
    <AlwaysFailure/>
  </BehaviorTree>
</root>
