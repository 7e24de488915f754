<root BTCPP_format="4">
  <include path="lone.xml"/>
  <BehaviorTree ID="Main"><SubTree ID="BehaviorTree_0"/></BehaviorTree>
</root>
