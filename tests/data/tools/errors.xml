<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Wiat seconds="1"/>
      <Script code="x := 1 +"/>
      <Wait seconds="1" speed="2"/>
      <Sleep msec="soon"/>
      <AlwaysSuccess _skipIf="a &lt; (b"/>
      <SubTree ID="Nowhere"/>
    </Sequence>
  </BehaviorTree>
</root>
