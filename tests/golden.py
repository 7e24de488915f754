"""The BT.CPP 4.10 probe (tests/data/golden/btcpp-4.10/), rebuilt in aiobt: the same tree, the
same registrations (``MyAction``, ``MyCondition``, the JSON type ``Pose2D``), the same runs.

Also ``canonical_xml``: the XML BT.CPP writes "attribute order aside" (and port order aside,
since BT.CPP iterates an ``unordered_map`` there), for ``==`` comparisons.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Final

from lxml import etree

import aiobt
from aiobt import NodeStatus, input_port, output_port
from aiobt.ports import PortsList

GOLDEN: Final = Path(__file__).parent / "data" / "golden" / "btcpp-4.10"
PROBE_XML: Final = (GOLDEN / "probe_tree.xml").read_text()
#: How many times the probe ran its tree to completion.
PROBE_RUNS: Final = 2
#: The probe with a ``Leaf`` (a simple action, to register in both engines: behaviortreepy
#: registers no ports) in place of ``MyAction``, and a ReactiveFallback that halts nothing.
PROBE_WITH_LEAVES: Final = """
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="root_seq">
      <Script code="counter:=0; value:=3; flag:=true; ratio:=0.5; label:='hi'"/>
      <Leaf name="act" _onSuccess="counter+=1"/>
      <SubTree ID="Child" name="child_named" value="{counter}"/>
      <SubTree ID="Child" _autoremap="true"/>
      <Fallback>
        <Inverter><AlwaysSuccess/></Inverter>
        <Leaf name="fb_ok" _skipIf="counter > 100"/>
      </Fallback>
      <ReactiveFallback><AlwaysFailure/><Leaf name="last"/></ReactiveFallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <Sequence><ScriptCondition code="value >= 0"/><Leaf name="child_ok"/></Sequence>
  </BehaviorTree>
</root>
"""


@dataclass
class Pose2D:
    x: float
    y: float


class MyAction(aiobt.StatefulActionNode):
    """RUNNING for ``ticks`` ticks, then writes ``msg`` and ``pose`` and succeeds."""

    ports: ClassVar[PortsList] = (
        input_port("ticks", int, 2, "how many ticks RUNNING"),
        output_port("msg", str, description="a message"),
        output_port("pose", Pose2D),
    )

    def on_start(self) -> NodeStatus:
        self._count = 0
        return NodeStatus.RUNNING

    def on_running(self) -> NodeStatus:
        self._count += 1
        if self._count >= self.get_input("ticks"):
            self.set_output("msg", "done")
            self.set_output("pose", Pose2D(1.5, -2.0))
            return NodeStatus.SUCCESS
        return NodeStatus.RUNNING


def probe_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("MyAction", MyAction)
    factory.register_simple_condition(
        "MyCondition", lambda node: True, [input_port("threshold", float, 0.25, "a threshold")]
    )
    return factory


def probe_tree() -> aiobt.Tree:
    factory = probe_factory()
    factory.register_behavior_tree_from_text(PROBE_XML)
    return factory.create_tree("MainTree")


async def run_probe(tree: aiobt.Tree) -> None:
    """What the probe did: tick until the tree completes, ``PROBE_RUNS`` times."""
    async with tree:
        for _ in range(PROBE_RUNS):
            while await tree.tick_once() is NodeStatus.RUNNING:
                pass


_MODEL_TAGS: Final = frozenset({"Action", "Condition", "Control", "Decorator", "SubTree"})


def _canonical(element: etree._Element, in_models: bool) -> Any:
    children = [
        _canonical(child, element.tag == "TreeNodesModel")
        for child in element
        if not isinstance(child, etree._Comment)
    ]
    if in_models and element.tag in _MODEL_TAGS:
        children.sort()
    text = (element.text or "").strip() or None
    return (element.tag, tuple(sorted(element.attrib.items())), text, tuple(children))


def canonical_xml(text: str) -> Any:
    """``text`` as nested tuples: attributes sorted, a model's ports sorted."""
    return _canonical(etree.fromstring(text.encode("utf-8")), False)


def golden(name: str) -> str:
    return (GOLDEN / name).read_text()
