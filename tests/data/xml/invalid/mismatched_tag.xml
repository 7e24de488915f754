<!-- error: Error parsing the XML: Opening and ending tag mismatch: Sequence line 4 and BehaviorTree -->
<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <Sequence>
      <AlwaysSuccess/>
  </BehaviorTree>
</root>
