<?xml version="1.0" encoding="UTF-8"?>
<!-- In the style of BehaviorTree.CPP's tutorials on scripting and pre/post conditions: the
     scripts use bare && in attribute values, as the tutorials write them (tinyxml2 accepts
     them; strict XML would need &amp;&amp;). -->
<root BTCPP_format="4">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Script code=" msg := 'hello world'; A := 42; B := 3.5 "/>
      <Script code=" ready := A > B && msg != '' "/>
      <Precondition if="A > B && ready" else="FAILURE">
        <Sequence>
          <SaySomething name="say_a"/>
          <SaySomething name="say_b" _skipIf="B > 10 && A > 10"/>
        </Sequence>
      </Precondition>
      <ScriptCondition code="A == 42 && B &lt; 4"/>
      <Fallback>
        <OpenDoor name="open" _onFailure="attempts := attempts + 1"/>
        <RetryUntilSuccessful num_attempts="3">
          <PickLock name="pick" _onFailure="attempts := attempts + 1"/>
        </RetryUntilSuccessful>
      </Fallback>
      <PassThroughDoor name="pass" _successIf="door_open && attempts > 5"
                       _onSuccess="inside := true && msg == 'hello world'"/>
    </Sequence>
  </BehaviorTree>
</root>
