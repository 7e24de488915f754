"""Quiet nodes: a tick costs in proportion to what changed, not to the children waiting."""

from __future__ import annotations

from typing import Any, ClassVar

import anyio
import anyio.lowlevel

import aiobt
from aiobt import NodeStatus

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


class Counted(aiobt.CoroActionNode):
    """A coroutine action waiting for its own event; counts its ticks."""

    events: ClassVar[dict[str, anyio.Event]]
    ticks: ClassVar[dict[str, int]]

    def __init__(self, name: str, config: aiobt.NodeConfig) -> None:
        super().__init__(name, config)
        self.events[name] = anyio.Event()
        self.ticks[name] = 0

    async def run(self) -> bool:
        await self.events[self.name].wait()
        return self.name != "fail"

    def tick(self) -> NodeStatus:
        self.ticks[self.name] += 1
        return super().tick()


def make(body: str) -> tuple[aiobt.Tree, type[Counted]]:
    class Work(Counted):
        events: ClassVar[dict[str, anyio.Event]] = {}
        ticks: ClassVar[dict[str, int]] = {}

    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Work", Work)
    return factory.create_tree_from_text(wrap(body)), Work


async def settle() -> None:
    for _ in range(5):
        await anyio.lowlevel.checkpoint()


async def test_parallel_ticks_only_the_child_whose_task_finished() -> None:
    tree, work = make('<Parallel><Work name="a"/><Work name="b"/><Work name="c"/></Parallel>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_exactly_once() is RUNNING
        assert work.ticks == {"a": 1, "b": 1, "c": 1}
        work.events["b"].set()
        await settle()
        assert await tree.tick_exactly_once() is RUNNING
        assert work.ticks == {"a": 1, "b": 2, "c": 1}
        work.events["a"].set()
        work.events["c"].set()
        await settle()
        assert await tree.tick_exactly_once() is SUCCESS
        assert work.ticks == {"a": 2, "b": 2, "c": 2}


async def test_parallel_all_ticks_only_woken_children() -> None:
    tree, work = make('<ParallelAll><Work name="a"/><Work name="fail"/></ParallelAll>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        work.events["fail"].set()
        await settle()
        assert await tree.tick_exactly_once() is RUNNING
        assert work.ticks == {"a": 1, "fail": 2}
        work.events["a"].set()
        await settle()
        assert await tree.tick_exactly_once() is FAILURE


async def test_nested_parallels_wake_through_the_quiet_chain() -> None:
    tree, work = make(
        '<Parallel><Parallel><Work name="a"/><Work name="b"/></Parallel><Work name="c"/></Parallel>'
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        work.events["a"].set()
        await settle()
        assert await tree.tick_exactly_once() is RUNNING
        assert work.ticks == {"a": 2, "b": 1, "c": 1}
        work.events["b"].set()
        work.events["c"].set()
        await settle()
        assert await tree.tick_exactly_once() is SUCCESS


async def test_while_condition_keeps_a_child_ticked_every_time() -> None:
    tree, work = make('<Parallel><Work name="a" _while="go"/><Work name="b"/></Parallel>')
    tree.root_blackboard().set("go", True)
    async with tree:
        for _ in range(3):
            assert await tree.tick_exactly_once() is RUNNING
        assert work.ticks == {"a": 3, "b": 1}
        tree.root_blackboard().set("go", False)
        assert await tree.tick_exactly_once() is RUNNING  # a halted and skipped, b waits
        work.events["b"].set()
        await settle()
        assert await tree.tick_exactly_once() is SUCCESS


async def test_thresholds_changed_on_the_blackboard_visit_every_child() -> None:
    tree, work = make(
        '<Parallel success_count="{n}"><Work name="a"/><Work name="b"/><Work name="c"/></Parallel>'
    )
    tree.root_blackboard().set("n", 3)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        work.events["a"].set()
        await settle()
        assert await tree.tick_exactly_once() is RUNNING
        tree.root_blackboard().set("n", 1)
        assert await tree.tick_exactly_once() is SUCCESS


async def test_sleep_nodes_are_quiet_until_their_timer_fires() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap('<Parallel><Sleep msec="1"/><Sleep msec="2"/><Sleep msec="3"/></Parallel>')
    )
    with anyio.fail_after(5):
        assert await tree.tick_while_running(sleep=None) is SUCCESS


async def test_many_waiting_children_finish_with_few_ticks() -> None:
    factory = aiobt.BehaviorTreeFactory()
    ticks: list[int] = []

    async def work(node: Any) -> bool:
        await anyio.sleep(0.001 * (node.uid % 7))
        return True

    factory.register_simple_action("W", work)
    tree = factory.create_tree_from_text(wrap("<Parallel>" + "<W/>" * 500 + "</Parallel>"))

    root = tree.root_node
    original = root.tick

    def counting_tick() -> NodeStatus:
        ticks.append(1)
        return original()

    root.tick = counting_tick  # type: ignore[method-assign]
    with anyio.fail_after(10):
        assert await tree.tick_while_running(sleep=None) is SUCCESS
    assert len(ticks) <= 50  # woken per batch of finished tasks, not per child
