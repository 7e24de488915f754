"""Timeout: the child is halted at the deadline, on the event loop; the next tick fails."""

from __future__ import annotations

from typing import Any

import anyio
import pytest

import aiobt
from aiobt import Blackboard, NodeStatus
from aiobt.nodes.decorators import TimeoutNode
from tests.loop_probe import counted_loop_steps
from tests.timing import anyio_backend, check_duration, virtual_time

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap

__all__ = ("anyio_backend", "virtual_time")  # the fixtures this module uses

#: The loop steps of one ``anyio.sleep`` of the test while nothing else runs: the timer's
#: callback and the task's wake-up, with room for a backend's bookkeeping.
MAX_STEPS_OF_ONE_SLEEP = 10


def _make(body: str, bb: Blackboard | None = None, *returns: NodeStatus) -> tuple[Any, Leaves]:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", *(returns or (RUNNING,)))
    leaves.condition("C", SUCCESS)
    return factory.create_tree_from_text(wrap(body), bb), leaves


def _timeout(tree: Any) -> TimeoutNode:
    node = tree.root_node
    assert isinstance(node, TimeoutNode)
    return node


async def test_timeout_child_finishing_in_time_cancels_the_timer() -> None:
    tree, leaves = _make('<Timeout msec="1000"><A name="a"/></Timeout>', None, RUNNING, SUCCESS)
    node = _timeout(tree)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        timer = node._timer
        assert timer is not None
        assert await tree.tick_exactly_once() is SUCCESS
        assert timer.cancelled
        assert node._timer is None
        await anyio.sleep(0.1)
        assert tree._context.wake_flag is False  # the cancelled timer never fired
    assert leaves["a"].counters() == {"starts": 1, "runs": 1, "halts": 0}


@pytest.mark.parametrize("child", [SUCCESS, FAILURE])
async def test_timeout_passes_a_completed_child_through(child: NodeStatus) -> None:
    tree, _ = _make('<Timeout msec="50"><A name="a"/></Timeout>', None, child)
    async with tree:
        assert await statuses(tree, 2) == [child, child]


async def test_timeout_halts_the_child_at_the_deadline_then_fails() -> None:
    """The conformance case timing_timeout_triggers: the halt happens during the pause."""
    tree, leaves = _make('<Timeout msec="150"><A name="action"/></Timeout>')
    recorder = Recorder(tree)
    async with tree:
        assert await tree.tick_once() is RUNNING
        assert recorder.take() == ["Timeout IDLE->RUNNING", "action IDLE->RUNNING"]
        await anyio.sleep(0.5)
        assert recorder.take() == ["action RUNNING->IDLE"]
        assert leaves["action"].counters() == {"starts": 1, "runs": 0, "halts": 1}
        assert await tree.tick_once() is FAILURE
        assert recorder.take() == ["Timeout RUNNING->FAILURE", "Timeout FAILURE->IDLE"]
    assert leaves["action"].counters() == {"starts": 1, "runs": 0, "halts": 1}


async def test_timeout_deadline_wakes_the_tree(virtual_time: bool) -> None:
    """Timeout 30 over a child that never ends -> FAILURE after 30 ms (spec §9.5 #68),
    even with ``sleep=None``: the deadline itself wakes the tree."""
    tree, _ = _make('<Timeout msec="30"><A name="a"/></Timeout>')
    start = anyio.current_time()
    with anyio.fail_after(10):
        assert await tree.tick_while_running(sleep=None) is FAILURE
    check_duration(anyio.current_time() - start, 0.03, virtual_time)


async def test_timeout_over_sleep_fails_at_the_deadline(virtual_time: bool) -> None:
    tree, _ = _make('<Timeout msec="30"><Sleep msec="200"/></Timeout>')
    start = anyio.current_time()
    assert await tree.tick_while_running(sleep=1.0) is FAILURE
    check_duration(anyio.current_time() - start, 0.03, virtual_time)


async def test_timeout_manual_ticks_running_failure_running() -> None:
    """Spec §9.5 #68: ticks with pauses longer than msec -> RUNNING, FAILURE, RUNNING."""
    tree, leaves = _make('<Timeout msec="30"><A name="a"/></Timeout>')
    async with tree:
        result = []
        for _ in range(3):
            result.append(await tree.tick_exactly_once())
            await anyio.sleep(0.05)
        assert result == [RUNNING, FAILURE, RUNNING]
    assert leaves["a"].counters()["starts"] == 2


async def _coroutine_child_case(cleanup_awaits: bool, virtual_time: bool) -> None:
    events: list[str] = []
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> NodeStatus:
        try:
            await anyio.sleep(10)
        finally:
            events.append("finally")
            if cleanup_awaits:
                with anyio.CancelScope(shield=True):
                    await anyio.sleep(0.01)
            events.append(f"cleaned, h={node.config.blackboard.get_entry('h') is not None}")
        return SUCCESS

    factory.register_simple_action("Work", work)
    tree = factory.create_tree_from_text(
        wrap('<Timeout msec="40"><Work _onHalted="h := 1"/></Timeout>')
    )
    start = anyio.current_time()
    with anyio.fail_after(10):
        assert await tree.tick_while_running(sleep=None) is FAILURE
    check_duration(anyio.current_time() - start, 0.04, virtual_time)
    assert events == ["finally", "cleaned, h=False"]
    assert tree.root_blackboard().get("h") == 1


async def test_timeout_halts_a_coroutine_child_cleanup_before_on_halted(
    virtual_time: bool,
) -> None:
    """The child's task is cancelled at the deadline; its ``finally`` runs before its
    ``_onHalted``, and both before the Timeout fails."""
    await _coroutine_child_case(cleanup_awaits=False, virtual_time=virtual_time)


@pytest.mark.parametrize("anyio_backend", ["asyncio", "trio"])
async def test_timeout_coroutine_child_cleanup_that_awaits_ends_before_on_halted() -> None:
    """Same with a ``finally`` that awaits (shielded). Real clocks only: on trio's
    MockClock the tree's wait for the timer task's settle() is a sleep(0) spin (see
    aiobt/_context.py TreeContext.settle), which keeps virtual time from advancing."""
    await _coroutine_child_case(cleanup_awaits=True, virtual_time=False)


async def test_timeout_zero_is_a_pass_through_without_timer() -> None:
    tree, leaves = _make(
        '<Timeout msec="0"><A name="a"/></Timeout>', None, RUNNING, RUNNING, SUCCESS
    )
    node = _timeout(tree)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert node._timer is None
        await anyio.sleep(0.05)
        assert await statuses(tree, 2) == [RUNNING, SUCCESS]
    assert leaves["a"].counters() == {"starts": 1, "runs": 2, "halts": 0}


async def test_timeout_halt_cancels_the_timer_and_the_next_start_rearms(
    virtual_time: bool,
) -> None:
    # The halt comes 170 ms before the deadline: margin for asyncio's real clock.
    tree, leaves = _make('<Timeout msec="200"><A name="a"/></Timeout>')
    node = _timeout(tree)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        timer = node._timer
        assert timer is not None
        await anyio.sleep(0.03)
        await tree.halt_tree()
        assert timer.cancelled
        assert node._timer is None
        assert leaves["a"].counters()["halts"] == 1
        await anyio.sleep(0.3)
        assert tree._context.wake_flag is False
        restart = anyio.current_time()
        assert await tree.tick_while_running(sleep=None) is FAILURE
    check_duration(anyio.current_time() - restart, 0.2, virtual_time)
    assert leaves["a"].counters() == {"starts": 2, "runs": 0, "halts": 2}


async def test_timeout_each_run_gets_its_own_deadline(virtual_time: bool) -> None:
    """A run that ends in time does not shorten the next one. (100 ms of margin between
    the end of the first run and its deadline, for asyncio's real clock.)"""
    tree, _ = _make('<Timeout msec="200"><A name="a"/></Timeout>', None, RUNNING, SUCCESS, RUNNING)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await anyio.sleep(0.1)
        assert await tree.tick_exactly_once() is SUCCESS
        start = anyio.current_time()
        assert await tree.tick_while_running(sleep=None) is FAILURE
    check_duration(anyio.current_time() - start, 0.2, virtual_time)


async def test_timeout_skipped_child_cancels_the_timer(virtual_time: bool) -> None:
    """Differs from BT.CPP (timer left armed): the run ends, the next start re-arms."""
    bb = Blackboard.create()
    bb.set("skip", True)
    tree, leaves = _make('<Timeout msec="50"><A name="a" _skipIf="skip"/></Timeout>', bb)
    node = _timeout(tree)
    async with tree:
        assert await tree.tick_exactly_once() is SKIPPED
        assert node.status is IDLE
        assert node._timer is None
        await anyio.sleep(0.04)
        bb.set("skip", False)
        start = anyio.current_time()
        assert await tree.tick_while_running(sleep=None) is FAILURE
    check_duration(anyio.current_time() - start, 0.05, virtual_time)
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}


async def test_timeout_skipped_in_a_sequence_leaves_no_timer() -> None:
    tree, leaves = _make(
        '<Sequence><Timeout msec="50"><C name="c" _skipIf="true"/></Timeout>'
        "<AlwaysSuccess/></Sequence>"
    )
    timeout = next(tree.root_node.iter_children())
    assert isinstance(timeout, TimeoutNode)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        assert timeout._timer is None
        assert timeout._started is False
        await anyio.sleep(0.1)
        assert tree._context.wake_flag is False
    assert leaves.counters() == {}


@pytest.mark.parametrize(
    ("xml", "initial"),
    [
        ('<Timeout msec="{ms}"><A name="a"/></Timeout>', None),
        ('<Timeout msec="{ms}"><A name="a"/></Timeout>', -5),
    ],
    ids=["missing-entry", "negative-entry"],
)
async def test_timeout_missing_msec_is_a_tick_error(xml: str, initial: object) -> None:
    bb = Blackboard.create()
    if initial is not None:
        bb.set("ms", initial)
    tree, _ = _make(xml, bb)
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == "Missing parameter [msec] in TimeoutNode"


def test_timeout_negative_literal_fails_the_load() -> None:
    with pytest.raises(aiobt.LogicError, match='"msec" and value "-1" can not be converted'):
        _make('<Timeout msec="-1"><A name="a"/></Timeout>')


@pytest.mark.parametrize("anyio_backend", ["asyncio", "trio"])
async def test_timeout_a_thousand_armed_timeouts_use_no_cpu_while_waiting() -> None:
    """1,000 armed deadlines are 1,000 heap entries and one sleeping task: while they wait,
    nothing polls them (the loop wakes for the test's own sleep only)."""
    body = "".join(f'<Timeout msec="60000"><A name="a{i}"/></Timeout>' for i in range(1000))
    tree, _ = _make(f'<Parallel success_count="-1" failure_count="1">{body}</Parallel>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert tree._context.timers.entries == 1000
        with counted_loop_steps() as steps:
            await anyio.sleep(0.3)
        assert steps[0] <= MAX_STEPS_OF_ONE_SLEEP, steps  # a 10 ms poll would be 30 or more
        await tree.halt_tree()
        # Cancelled entries are dropped once they outnumber the live ones.
        assert len(tree._context.timers) == 0
        assert tree._context.timers.entries <= 64


async def test_timeout_over_a_pending_coroutine_is_quiet_and_its_deadline_wakes_it(
    virtual_time: bool,
) -> None:
    """A Parallel skips quiet children; the deadline must make the Timeout tickable again,
    or the Parallel would never see it fail."""
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> NodeStatus:
        await anyio.sleep(10)
        return SUCCESS

    factory.register_simple_action("Work", work)
    tree = factory.create_tree_from_text(
        wrap(
            '<Parallel success_count="-1" failure_count="1">'
            '<Timeout msec="30"><Work/></Timeout><Timeout msec="60000"><Work/></Timeout>'
            "</Parallel>"
        )
    )
    async with tree:
        start = anyio.current_time()  # before the tick that arms the timers
        assert await tree.tick_exactly_once() is RUNNING
        first, second = tree.root_node.iter_children()
        # On a loaded machine the first tick itself can outlast the 30 ms deadline (CI saw
        # 115 ms): the first Timeout is then already awake, which is what this test is about.
        assert first._quiet or anyio.current_time() - start >= 0.03
        assert second._quiet
        with anyio.fail_after(5):
            assert await tree.tick_while_running(sleep=None) is FAILURE
    check_duration(anyio.current_time() - start, 0.03, virtual_time)


@pytest.mark.parametrize("anyio_backend", ["asyncio", "trio"])
async def test_timeout_failure_comes_after_the_halted_childs_cleanup() -> None:
    events: list[str] = []
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> NodeStatus:
        try:
            await anyio.sleep(10)
        finally:
            with anyio.CancelScope(shield=True):
                await anyio.sleep(0.02)
            events.append("cleaned")
        return SUCCESS

    factory.register_simple_action("Work", work)
    tree = factory.create_tree_from_text(wrap('<Timeout msec="20"><Work/></Timeout>'))
    async with tree:
        assert await tree.tick_while_running(sleep=None) is FAILURE
        assert events == ["cleaned"]


@pytest.mark.parametrize("anyio_backend", ["asyncio", "trio"])
async def test_timeout_a_thousand_coroutine_children_wait_without_cpu() -> None:
    """1,000 Timeouts over pending coroutine actions: the tree waits for wake-ups only."""
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> NodeStatus:
        await anyio.sleep(60)
        return SUCCESS

    factory.register_simple_action("Work", work)
    body = "".join('<Timeout msec="60000"><Work/></Timeout>' for _ in range(1000))
    tree = factory.create_tree_from_text(
        wrap(f'<Parallel success_count="-1" failure_count="1">{body}</Parallel>')
    )
    async with tree, anyio.create_task_group() as group:
        assert await tree.tick_exactly_once() is RUNNING
        group.start_soon(tree.tick_while_running, None)
        await anyio.sleep(0.05)  # let the 1,000 tasks start and the tree wait
        # Counted over the wait only: the halt that ends the test has steps of its own.
        with counted_loop_steps() as steps:
            await anyio.sleep(0.3)
        group.cancel_scope.cancel()
    assert steps[0] <= MAX_STEPS_OF_ONE_SLEEP, steps  # a 10 ms poll would be 30 or more
