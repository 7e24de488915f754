"""TreeObserver: per-node statistics, against BT.CPP 4.10's for the probe (golden
observer.txt), SKIPPED counted (unlike BT.CPP), a working reset."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeLookupError, NodeStatus, TreeObserver
from aiobt.testing import wrap_main
from tests.golden import golden, probe_tree, run_probe

pytestmark = pytest.mark.anyio


def _observer_txt(observer: TreeObserver) -> str:
    """The probe's observer.txt format."""
    lines = []
    for uid, path in observer.uid_to_path.items():
        s = observer.get_statistics(uid)
        lines.append(
            f"{uid} {path} last_result={s.last_result.name} current={s.current_status.name} "
            f"transitions={s.transitions_count} success={s.success_count} "
            f"failure={s.failure_count} skip={s.skip_count}"
        )
    return "\n".join(lines) + "\n"


async def test_statistics_match_btcpp() -> None:
    tree = probe_tree()
    observer = TreeObserver(tree)
    await run_probe(tree)
    assert _observer_txt(observer) == golden("observer.txt")
    assert observer.get_statistics("Inverter::13") == observer.get_statistics(13)
    assert observer.path_to_uid["child_named/child_ok"] == 7
    assert observer.get_statistics(1).last_timestamp > 0


async def test_statistics_are_up_to_date_when_read_mid_run() -> None:
    tree = probe_tree()
    observer = TreeObserver(tree)
    async with tree:
        assert await tree.tick_once() is NodeStatus.RUNNING
        act = observer.get_statistics("act")
        assert (act.current_status, act.transitions_count) == (NodeStatus.RUNNING, 1)
        assert observer.statistics[2].success_count == 1


def _skip_tree() -> aiobt.Tree:
    return aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<Sequence><AlwaysFailure name="x" _skipIf="true"/><AlwaysSuccess/></Sequence>')
    )


async def test_a_skipped_node_is_counted() -> None:
    """BT.CPP counts nothing for a skipped node (skip_count stays 0): docs/differences.md."""
    tree = _skip_tree()
    observer = TreeObserver(tree)
    assert await tree.tick_while_running() is NodeStatus.SUCCESS
    x = observer.get_statistics("x")
    assert (x.skip_count, x.transitions_count, x.current_status, x.last_result) == (
        1,
        1,
        NodeStatus.IDLE,
        NodeStatus.IDLE,
    )


async def test_reset_statistics_starts_afresh() -> None:
    tree = _skip_tree()
    observer = TreeObserver(tree)
    await tree.tick_while_running()
    observer.reset_statistics()
    assert observer.get_statistics("x") == aiobt.NodeStatistics()
    await tree.tick_while_running()
    assert observer.get_statistics("x").skip_count == 1


async def test_closed_or_disabled_observer_stops_counting() -> None:
    tree = _skip_tree()
    observer = TreeObserver(tree)
    observer.enabled = False
    await tree.tick_while_running()
    assert observer.get_statistics("x").skip_count == 0
    observer.enabled = True
    await tree.tick_while_running()
    with observer:
        pass
    await tree.tick_while_running()
    assert observer.get_statistics("x").skip_count == 1


async def test_each_observer_sees_its_own_lifetime() -> None:
    tree = _skip_tree()
    first = TreeObserver(tree)
    await tree.tick_while_running()
    second = TreeObserver(tree)
    await tree.tick_while_running()
    assert first.get_statistics("x").skip_count == 2
    assert second.get_statistics("x").skip_count == 1


def test_unknown_and_ambiguous_nodes_are_refused() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<Sequence><AlwaysSuccess name="a"/><AlwaysSuccess name="a"/></Sequence>')
    )
    observer = TreeObserver(tree)
    with pytest.raises(NodeLookupError) as missing:
        observer.get_statistics("nope")
    assert str(missing.value) == "TreeObserver: no node with the path 'nope' in the tree"
    with pytest.raises(NodeLookupError) as uid:
        observer.get_statistics(99)
    assert str(uid.value) == "TreeObserver: no node with uid 99 in the tree"
    with pytest.raises(NodeLookupError) as ambiguous:
        observer.get_statistics("a")
    assert str(ambiguous.value) == (
        "TreeObserver: the path 'a' names 2 nodes (uids 2, 3): ask by uid, or give them "
        "different names"
    )
    assert observer.get_statistics(3).transitions_count == 0
