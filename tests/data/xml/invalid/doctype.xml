<?xml version="1.0"?>
<!-- error: DTDs and entity declarations are not allowed -->
<!DOCTYPE root [ <!ENTITY greeting "hello"> ]>
<root BTCPP_format="4">
  <BehaviorTree ID="T"><Log message="&greeting;"/></BehaviorTree>
</root>
