"""Coroutine actions: RUNNING is a pending task; halting cancels it, awaits its cleanup, then
runs ``_onHalted``; exceptions surface as NodeExecutionError after the tree was halted."""

from __future__ import annotations

from typing import Any

import anyio
import anyio.lowlevel
import pytest

import aiobt
from aiobt import NodeStatus

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


async def no_await(node: Any) -> bool:
    return True


async def with_await(node: Any) -> bool:
    await anyio.lowlevel.checkpoint()
    return True


async def await_not_taken(node: Any) -> bool:
    if node.name == "never":
        await anyio.sleep(1)
    return True


@pytest.mark.parametrize("function", [no_await, await_not_taken])
async def test_an_action_that_does_not_suspend_finishes_in_the_tick_that_starts_it(
    function: Any,
) -> None:
    """Whatever its code looks like: an await on a path not taken changes nothing."""
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", function)
    tree = factory.create_tree_from_text(
        wrap('<Sequence><Act name="a"/><Act name="b"/></Sequence>')
    )
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS


async def test_running_means_started_so_a_halt_right_after_runs_the_cleanup() -> None:
    factory = aiobt.BehaviorTreeFactory()
    events: list[str] = []

    async def act(node: Any) -> bool:
        events.append("started")
        try:
            await anyio.sleep(10)
        finally:
            events.append("cleanup")
        return True

    factory.register_simple_action("Act", act)
    tree = factory.create_tree_from_text(wrap("<Act/>"))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert events == ["started"]
        await tree.halt_tree()
        assert events == ["started", "cleanup"]


async def test_coroutine_without_await_finishes_in_the_same_tick() -> None:
    factory = aiobt.BehaviorTreeFactory()
    calls: list[str] = []

    async def check(node: Any) -> aiobt.NodeStatus:
        calls.append(node.name)
        return FAILURE

    factory.register_simple_action("Check", check)
    tree = factory.create_tree_from_text(wrap('<Check name="c"/>'))
    async with tree:
        assert await tree.tick_exactly_once() is FAILURE
    assert calls == ["c"]


@pytest.mark.parametrize(
    ("value", "expected"),
    [(True, SUCCESS), (None, SUCCESS), (False, FAILURE), (SUCCESS, SUCCESS), (FAILURE, FAILURE)],
)
async def test_coroutine_return_values_map_to_statuses(value: object, expected: NodeStatus) -> None:
    factory = aiobt.BehaviorTreeFactory()

    async def act(node: Any) -> object:
        await anyio.lowlevel.checkpoint()
        return value

    factory.register_simple_action("Act", act)
    tree = factory.create_tree_from_text(wrap("<Act/>"))
    assert await tree.tick_while_running(sleep=None) is expected


async def test_coroutine_is_running_while_its_task_is_pending() -> None:
    factory = aiobt.BehaviorTreeFactory()
    release = anyio.Event()

    async def wait(node: Any) -> bool:
        await release.wait()
        return True

    factory.register_simple_action("Wait", wait)
    tree = factory.create_tree_from_text(wrap("<Wait/>"))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_exactly_once() is RUNNING
        release.set()
        await anyio.sleep(0.01)
        assert await tree.tick_exactly_once() is SUCCESS


async def test_finished_task_wakes_tick_while_running_at_once() -> None:
    factory = aiobt.BehaviorTreeFactory()

    async def quick(node: Any) -> bool:
        await anyio.sleep(0.001)
        return True

    factory.register_simple_action("Quick", quick)
    tree = factory.create_tree_from_text(wrap("<Quick/>"))
    with anyio.fail_after(5):  # with sleep=None only the wake-up can end this
        assert await tree.tick_while_running(sleep=None) is SUCCESS


async def test_halt_cancels_the_task_and_awaits_cleanup_before_on_halted() -> None:
    factory = aiobt.BehaviorTreeFactory()
    log: list[str] = []
    started = anyio.Event()

    async def work(node: Any) -> bool:
        try:
            started.set()
            await anyio.sleep_forever()
        finally:
            log.append("cleanup start")
            with anyio.CancelScope(shield=True):
                await anyio.sleep(0.01)
            log.append(f"cleanup end, h set: {'h' in node.config.blackboard}")
        return True

    factory.register_simple_action("Work", work)
    tree = factory.create_tree_from_text(wrap('<Work _onHalted="h:=1"/>'))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await started.wait()
        await tree.halt_tree()
        log.append(f"after halt h={tree.root_blackboard().get('h')}")
    assert log == ["cleanup start", "cleanup end, h set: False", "after halt h=1"]


async def test_cancelling_tick_while_running_halts_and_reraises() -> None:
    factory = aiobt.BehaviorTreeFactory()
    log: list[str] = []

    async def work(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            log.append(f"cleanup {node.name}")
        return True

    factory.register_simple_action("Work", work)
    tree = factory.create_tree_from_text(
        wrap(
            "<Parallel>"
            '<Work name="a" _onHalted="ha:=1"/><Work name="b" _onHalted="hb:=1"/>'
            "</Parallel>"
        )
    )
    with anyio.move_on_after(0.05) as scope:
        await tree.tick_while_running(sleep=None)
    assert scope.cancelled_caught
    assert sorted(log) == ["cleanup a", "cleanup b"]
    bb = tree.root_blackboard()
    assert bb.get("ha") == 1 and bb.get("hb") == 1


async def test_exception_in_action_halts_the_rest_and_names_the_node() -> None:
    factory = aiobt.BehaviorTreeFactory()
    log: list[str] = []

    async def boom(node: Any) -> bool:
        await anyio.sleep(0.001)
        raise ValueError("boom")

    async def long(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            log.append("long cleaned up")
        return True

    factory.register_simple_action("Boom", boom)
    factory.register_simple_action("Long", long)
    tree = factory.create_tree_from_text(
        wrap('<Parallel><Long _onHalted="h:=1"/><Boom name="bad"/></Parallel>')
    )
    with pytest.raises(aiobt.NodeExecutionError) as info:
        await tree.tick_while_running(sleep=None)
    error = info.value
    assert error.node_path == "bad"
    assert error.registration_id == "Boom"
    assert isinstance(error.__cause__, ValueError)
    assert str(error) == "Exception in node 'bad' [Boom]: boom"
    assert log == ["long cleaned up"]
    assert tree.root_blackboard().get("h") == 1


async def test_halt_timeout_raises_instead_of_hanging() -> None:
    factory = aiobt.BehaviorTreeFactory(halt_timeout=0.05)
    stop = anyio.Event()

    async def stubborn(node: Any) -> bool:
        while not stop.is_set():
            try:
                await anyio.sleep(0.01)
            except anyio.get_cancelled_exc_class():  # noqa: PERF203 - the fault under test
                if stop.is_set():
                    raise
        return True

    factory.register_simple_action("Stubborn", stubborn)
    tree = factory.create_tree_from_text(wrap("<Stubborn/>"))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await anyio.sleep(0.01)
        with pytest.raises(aiobt.HaltTimeoutError, match="did not finish within the halt timeout"):
            await tree.halt_tree()
        stop.set()


async def test_tick_once_outside_the_scope_is_a_clear_error() -> None:
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> bool:
        await anyio.lowlevel.checkpoint()
        return True

    factory.register_simple_action("Work", work)
    tree = factory.create_tree_from_text(wrap("<Work/>"))
    with pytest.raises(aiobt.TreeStateError, match="async with tree"):
        await tree.tick_once()
