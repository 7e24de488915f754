"""Node UIDs, full paths and write_tree_to_xml against BehaviorTree.CPP 4.8.2 (behaviortreepy).

behaviortreepy exposes no tree walk, but its ``FileLogger`` embeds
``WriteTreeToXML(tree, true, true)`` in the ``.btlog`` header: every node with its ``_uid``,
every SubTree with its ``_fullpath``, every instance with its path. Leaves also report their
``uid()`` and ``full_path()`` when ticked. Both are compared with aiobt's, for trees with
nested, named, unnamed and repeated SubTrees. The ``<TreeNodesModel>`` is left out: 4.8.2's
built-in models differ from 4.10's (those are checked against the 4.10 golden files).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt.loggers import read_btlog
from aiobt.loggers.node_table import nodes_from_tree_xml
from tests.golden import PROBE_WITH_LEAVES, canonical_xml

pytestmark = [pytest.mark.anyio, pytest.mark.oracle]

NESTED = """
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="top">
      <SubTree ID="A" name="a_named" x="{=}" y="42" z="{zz}" _skipIf="false"/>
      <SubTree ID="B"/>
      <SubTree ID="B" name="B"/>
      <Action ID="Leaf" name="explicit"/>
      <Control ID="Sequence"><Leaf/><Leaf name="Leaf"/></Control>
      <RunOnce><Leaf _post="p:=1" _onSuccess="s:=2" _failureIf="false" _while="true"/></RunOnce>
      <Parallel><Leaf/></Parallel>
      <RetryUntilSuccessful num_attempts="3"><Leaf/></RetryUntilSuccessful>
      <Script code="a:='x&amp;y' ; b:= 1 &lt; 2"/>
      <SetBlackboard value="3" output_key="k"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="A">
    <Sequence>
      <Leaf name="in_a"/>
      <SubTree ID="B" _autoremap="true"/>
      <SubTree ID="B" name="deep"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="B">
    <Fallback name="fb"><Leaf name="b_leaf"/></Fallback>
  </BehaviorTree>
</root>
"""

CHAIN = """
<root BTCPP_format="4" main_tree_to_execute="T0">
  <BehaviorTree ID="T0"><Sequence><Leaf/><SubTree ID="T1"/><SubTree ID="T1" name="second"/>
    <Leaf name="last"/></Sequence></BehaviorTree>
  <BehaviorTree ID="T1"><Sequence><SubTree ID="T2" name="two"/><Leaf/><SubTree ID="T2"/>
    </Sequence></BehaviorTree>
  <BehaviorTree ID="T2"><Sequence name="T2"><SubTree ID="T3"/><Leaf name="T2"/></Sequence>
    </BehaviorTree>
  <BehaviorTree ID="T3"><Leaf name="bottom"/></BehaviorTree>
</root>
"""

#: Built-ins with ports and defaults, written but never ticked.
BUILTINS = """
<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence>
  <Switch2 variable="{v}" case_1="1" case_2="two"><Leaf/><Leaf/><Leaf/></Switch2>
  <Timeout msec="100"><Leaf/></Timeout>
  <Delay delay_msec="5"><Leaf/></Delay>
  <LoopInt queue="1;2;3" value="{item}"><Leaf/></LoopInt>
  <LoopString queue="{names}" if_empty="FAILURE"><Leaf/></LoopString>
  <Precondition if="a > 1"><Leaf/></Precondition>
  <WhileDoElse><Leaf/><Leaf/><Leaf/></WhileDoElse>
  <IfThenElse><Leaf/><Leaf/></IfThenElse>
  <ReactiveSequence><Leaf/></ReactiveSequence>
  <ReactiveFallback><Leaf/></ReactiveFallback>
  <SequenceWithMemory><Leaf/></SequenceWithMemory>
  <ParallelAll max_failures="2"><Leaf/></ParallelAll>
  <Repeat num_cycles="2"><Leaf/></Repeat>
  <UnsetBlackboard key="k"/>
  <SkipUnlessUpdated entry="e"><Leaf/></SkipUnlessUpdated>
  <WasEntryUpdated entry="e"/>
  <ForceFailure><AlwaysSuccess/></ForceFailure>
  <KeepRunningUntilFailure><AlwaysFailure/></KeepRunningUntilFailure>
  <Sleep msec="10"/>
</Sequence></BehaviorTree></root>
"""

TREES = {"nested": (NESTED, True), "probe": (PROBE_WITH_LEAVES, True), "chain": (CHAIN, True)}
TREES["builtins"] = (BUILTINS, False)


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


def _oracle(bt: Any, xml: str, tick: bool, log: Path) -> tuple[str, list[tuple[int, str]]]:
    leaves: list[tuple[int, str]] = []

    def leaf(node: Any) -> Any:
        leaves.append((node.uid(), node.full_path()))
        return bt.NodeStatus.SUCCESS

    factory = bt.BehaviorTreeFactory()
    factory.register_simple_action("Leaf", leaf)
    tree = factory.create_tree_from_text(xml)
    logger = bt.FileLogger(tree, str(log))
    logger.flush()
    del logger
    if tick:
        assert tree.tick_while_running(0) == bt.NodeStatus.SUCCESS
    return read_btlog(log).xml, leaves


async def _aiobt(xml: str, tick: bool) -> tuple[aiobt.Tree, list[tuple[int, str]]]:
    leaves: list[tuple[int, str]] = []

    def leaf(node: aiobt.TreeNode) -> aiobt.NodeStatus:
        leaves.append((node.uid, node.full_path))
        return aiobt.NodeStatus.SUCCESS

    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Leaf", leaf)
    tree = factory.create_tree_from_text(xml)
    if tick:
        assert await tree.tick_while_running(0) is aiobt.NodeStatus.SUCCESS
    return tree, leaves


def _trees_only(text: str) -> Any:
    root = canonical_xml(text)
    return [child for child in root[3] if child[0] == "BehaviorTree"]


@pytest.mark.parametrize("name", list(TREES))
async def test_uids_paths_and_tree_xml_match_btcpp(bt: Any, name: str, tmp_path: Path) -> None:
    xml, tick = TREES[name]
    theirs, their_leaves = _oracle(bt, xml, tick, tmp_path / "oracle.btlog")
    tree, leaves = await _aiobt(xml, tick)
    assert leaves == their_leaves
    ours = aiobt.write_tree_to_xml(tree, True, True)
    assert _trees_only(ours) == _trees_only(theirs)
    # Every node's uid and full path (BT.CPP's rebuilt from its XML, as Groot2 does).
    mine = {node.uid: node.full_path for info in tree.subtrees for node in info.nodes}
    assert mine == {uid: node.path for uid, node in nodes_from_tree_xml(theirs).items()}
    # Without metadata the trees still match (no _uid, no SubTree _fullpath).
    plain = aiobt.write_tree_to_xml(tree, False, False)
    assert "_uid" not in plain
    assert len(_trees_only(plain)) == len(_trees_only(theirs))
