"""Pre- and post-tick callbacks and the tick monitor (BT.CPP ``setPreTickFunction``,
``setPostTickFunction``, ``setTickMonitorCallback``), on which Groot2's hooks are built."""

from __future__ import annotations

from typing import Any

import anyio

import aiobt
from aiobt import NodeStatus
from aiobt.testing import wrap_main

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


def make_tree(body: str) -> tuple[aiobt.Tree, list[str]]:
    calls: list[str] = []
    factory = aiobt.BehaviorTreeFactory()

    def act(node: Any) -> NodeStatus:
        calls.append(f"tick {node.name}")
        return SUCCESS

    factory.register_simple_action("Act", act)
    return factory.create_tree_from_text(wrap_main(body)), calls


def node(tree: aiobt.Tree, name: str) -> aiobt.TreeNode:
    return next(n for n in tree.iter_nodes() if n.name == name)


async def test_a_pre_tick_status_replaces_the_tick() -> None:
    tree, calls = make_tree('<Sequence><Act name="a"/><Act name="b"/></Sequence>')
    node(tree, "a").set_pre_tick_function(lambda n: FAILURE)
    async with tree:
        assert await tree.tick_once() is FAILURE
    assert calls == []


async def test_a_pre_tick_returning_none_or_running_lets_the_tick_run() -> None:
    tree, calls = make_tree('<Sequence><Act name="a"/><Act name="b"/></Sequence>')
    seen: list[str] = []
    node(tree, "a").set_pre_tick_function(lambda n: seen.append(n.name))
    node(tree, "b").set_pre_tick_function(lambda n: RUNNING)
    async with tree:
        assert await tree.tick_once() is SUCCESS
    assert seen == ["a"]
    assert calls == ["tick a", "tick b"]


async def test_a_pre_condition_that_decides_skips_the_pre_tick_callback() -> None:
    tree, calls = make_tree('<Act name="a" _skipIf="true"/>')
    seen: list[str] = []
    node(tree, "a").set_pre_tick_function(lambda n: seen.append("pre"))
    async with tree:
        assert await tree.tick_once() is NodeStatus.SKIPPED
    assert seen == [] and calls == []


async def test_a_post_tick_status_replaces_the_result_after_the_post_conditions() -> None:
    tree, calls = make_tree('<Act name="a" _onSuccess="ok := true"/>')
    node(tree, "a").set_post_tick_function(lambda n, status: FAILURE)
    async with tree:
        assert await tree.tick_once() is FAILURE
    assert tree.root_blackboard().get("ok") == 1  # _onSuccess saw the real result
    assert calls == ["tick a"]


async def test_the_tick_monitor_gets_the_status_and_the_duration() -> None:
    factory = aiobt.BehaviorTreeFactory()

    async def slow(node: Any) -> bool:
        await anyio.sleep(0.01)
        return True

    factory.register_simple_action("Slow", slow)
    tree = factory.create_tree_from_text(wrap_main('<Slow name="s"/>'))
    seen: list[tuple[NodeStatus, float]] = []
    node(tree, "s").set_tick_monitor_callback(lambda n, status, took: seen.append((status, took)))
    assert await tree.run() is SUCCESS
    assert [status for status, _ in seen] == [RUNNING, SUCCESS]
    assert all(took >= 0 for _, took in seen)


async def test_removing_the_callbacks_restores_the_plain_tick() -> None:
    tree, _ = make_tree('<Act name="a"/>')
    a = node(tree, "a")
    a.set_pre_tick_function(lambda n: FAILURE)
    a.set_pre_tick_function(None)
    assert a._conditions is None  # back on the fast path
    async with tree:
        assert await tree.tick_once() is SUCCESS


async def test_a_hooked_node_under_a_parallel_is_ticked_although_it_waits() -> None:
    """A pending coroutine action is quiet (a Parallel skips it); with a pre-tick callback
    it is ticked every time, as in BT.CPP."""
    factory = aiobt.BehaviorTreeFactory()

    async def wait(node: Any) -> bool:
        await anyio.sleep(10)
        return True

    factory.register_simple_action("Wait", wait)
    tree = factory.create_tree_from_text(
        wrap_main('<Parallel><Wait name="w"/><Sleep msec="10000"/></Parallel>')
    )
    seen: list[NodeStatus] = []
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        node(tree, "w").set_pre_tick_function(lambda n: seen.append(n.status))
        for _ in range(3):
            await tree.tick_exactly_once()
    assert seen == [RUNNING, RUNNING, RUNNING]
