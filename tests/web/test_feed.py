"""TreeFeed: what the viewer knows of a tree, on both backends, without any server."""

from __future__ import annotations

import anyio
import anyio.lowlevel
import pytest

from aiobt import BehaviorTreeFactory, NodeStatus, TreeNode
from aiobt.testing import wrap_main
from aiobt.web import feed as feed_module
from aiobt.web.feed import TreeFeed

XML = wrap_main('<Sequence><Script code="v := 2"/><Act name="a"/><Act name="b"/></Sequence>')


def _tree() -> tuple[BehaviorTreeFactory, TreeFeed]:
    factory = BehaviorTreeFactory()

    async def act(node: TreeNode) -> None:
        await anyio.lowlevel.checkpoint()

    factory.register_simple_action("Act", act)
    tree = factory.create_tree_from_text(XML)
    return factory, TreeFeed(tree)


async def test_changes_are_coalesced_per_node_and_the_last_active_status_kept() -> None:
    _, feed = _tree()
    seq, state = feed.state()
    assert (seq, state) == (0, [[i, "IDLE", None] for i in range(4)])
    assert await feed.tree.tick_while_running() is NodeStatus.SUCCESS
    changes = feed.changes(0)
    assert changes is not None
    seq, nodes = changes
    assert sorted(nodes) == [
        [0, "IDLE", "SUCCESS"],
        [1, "IDLE", "SUCCESS"],
        [2, "IDLE", "SUCCESS"],
        [3, "IDLE", "SUCCESS"],
    ]
    assert feed.changes(seq) == (seq, [])
    assert feed.blackboards() == [{"scope": "MainTree", "tree": "MainTree", "entries": {"v": 2}}]


async def test_a_reader_behind_the_log_gets_none(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(feed_module, "LOG_SIZE", 3)
    _, feed = _tree()
    await feed.tree.tick_while_running()
    assert feed.changes(0) is None
    seq, _ = feed.state()
    assert feed.changes(seq - 2) is not None


async def test_closed_feed_records_nothing() -> None:
    _, feed = _tree()
    feed.close()
    await feed.tree.tick_while_running()
    assert feed.state()[0] == 0


def test_structure_lists_ports_and_children() -> None:
    _, feed = _tree()
    structure = feed.structure()
    assert structure["label"] == "MainTree"
    assert structure["nodes"][0]["children"] == [1, 2, 3]
    assert structure["nodes"][1]["ports"] == {"code": ["v := 2", "input"]}
