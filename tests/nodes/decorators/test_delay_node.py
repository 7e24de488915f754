"""Delay: RUNNING until a timer on the tree's event loop fires, then the child is ticked."""

from __future__ import annotations

from typing import Any

import anyio
import pytest

import aiobt
from aiobt import Blackboard, NodeStatus
from aiobt.nodes.decorators import DelayNode
from tests.timing import anyio_backend, check_duration, virtual_time

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap

__all__ = ("anyio_backend", "virtual_time")  # the fixtures this module uses


def _make(body: str, bb: Blackboard | None = None, *returns: NodeStatus) -> tuple[Any, Leaves]:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", *(returns or (RUNNING, SUCCESS)))
    leaves.condition("C", SUCCESS)
    return factory.create_tree_from_text(wrap(body), bb), leaves


def _delay(tree: Any) -> DelayNode:
    node = tree.root_node
    assert isinstance(node, DelayNode)
    return node


async def test_delay_first_tick_is_running_without_ticking_the_child() -> None:
    tree, leaves = _make('<Delay delay_msec="1000"><C name="c"/></Delay>')
    recorder = Recorder(tree)
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, RUNNING]
        assert leaves.counters() == {}
        assert recorder.take() == ["Delay IDLE->RUNNING"]


async def test_delay_zero_still_waits_for_one_tick(virtual_time: bool) -> None:
    """Even delay_msec=0 returns RUNNING first; the timer's wake-up re-ticks at once."""
    tree, leaves = _make('<Delay delay_msec="0"><C name="c"/></Delay>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        start = anyio.current_time()
        assert await tree.tick_while_running(sleep=None) is SUCCESS
        check_duration(anyio.current_time() - start, 0.0, virtual_time)
    assert leaves["c"].counters() == {"ticks": 1}


async def test_delay_ticks_after_the_delay_then_waits_again() -> None:
    """Spec §9.5 #66: pauses longer than the delay -> RUNNING, SUCCESS, RUNNING, SUCCESS."""
    tree, leaves = _make('<Delay delay_msec="20"><C name="c"/></Delay>')
    async with tree:
        result = []
        for _ in range(4):
            result.append(await tree.tick_exactly_once())
            await anyio.sleep(0.05)
        assert result == [RUNNING, SUCCESS, RUNNING, SUCCESS]
    assert leaves["c"].counters() == {"ticks": 2}


async def test_delay_timer_wakes_the_tree(virtual_time: bool) -> None:
    """With ``sleep=None`` the loop waits for wake-ups only: the timer must emit one."""
    tree, _ = _make('<Delay delay_msec="50"><C name="c"/></Delay>')
    start = anyio.current_time()
    with anyio.fail_after(10):
        assert await tree.tick_while_running(sleep=None) is SUCCESS
    check_duration(anyio.current_time() - start, 0.05, virtual_time)


@pytest.mark.parametrize("final", [SUCCESS, FAILURE])
async def test_delay_passes_the_child_through_once_the_delay_is_over(final: NodeStatus) -> None:
    tree, leaves = _make('<Delay delay_msec="10"><A name="a"/></Delay>', None, RUNNING, final)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await anyio.sleep(0.03)
        assert await statuses(tree, 2) == [RUNNING, final]
        assert leaves["a"].status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 1, "halts": 0}


async def test_delay_halt_cancels_the_timer_and_restarts_in_full(virtual_time: bool) -> None:
    # The halt comes 170 ms before the timer: margin for asyncio's real clock.
    tree, leaves = _make('<Delay delay_msec="200"><C name="c"/></Delay>')
    node = _delay(tree)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        timer = node._timer
        assert timer is not None
        await anyio.sleep(0.03)
        await tree.halt_tree()
        assert timer.cancelled
        assert node._timer is None
        await anyio.sleep(0.3)
        assert tree._context.wake_flag is False  # the cancelled timer never fired
        restart = anyio.current_time()
        assert await tree.tick_while_running(sleep=None) is SUCCESS
    check_duration(anyio.current_time() - restart, 0.2, virtual_time)
    assert leaves["c"].counters() == {"ticks": 1}


async def test_delay_halt_halts_the_running_child() -> None:
    tree, leaves = _make('<Delay delay_msec="0"><A name="a"/></Delay>', None, RUNNING)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await anyio.sleep(0.01)
        assert await tree.tick_exactly_once() is RUNNING  # the child started
        await tree.halt_tree()
        assert leaves["a"].status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}


async def test_delay_skipped_child_ends_the_run_and_the_next_tick_waits_again() -> None:
    """Differs from BT.CPP, whose Delay over a skipped child gives RUNNING, SKIPPED,
    SKIPPED, SKIPPED (spec §9.1 #6): the node ends IDLE after SKIPPED, its run is over."""
    tree, leaves = _make('<Delay delay_msec="20"><C name="c" _skipIf="true"/></Delay>')
    async with tree:
        result = []
        for _ in range(4):
            result.append(await tree.tick_exactly_once())
            await anyio.sleep(0.05)
        assert result == [RUNNING, SKIPPED, RUNNING, SKIPPED]
        assert tree.root_node.status is IDLE
    assert leaves.counters() == {}


@pytest.mark.parametrize(
    ("xml", "initial"),
    [
        ('<Delay delay_msec="{ms}"><C name="c"/></Delay>', None),
        ('<Delay delay_msec="{ms}"><C name="c"/></Delay>', -1),
    ],
    ids=["missing-entry", "negative-entry"],
)
async def test_delay_missing_delay_msec_is_a_tick_error(xml: str, initial: object) -> None:
    bb = Blackboard.create()
    if initial is not None:
        bb.set("ms", initial)
    tree, _ = _make(xml, bb)
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == "Missing parameter [delay_msec] in DelayNode"


def test_delay_negative_literal_fails_the_load() -> None:
    with pytest.raises(aiobt.LogicError, match='"delay_msec" and value "-5" can not be'):
        _make('<Delay delay_msec="-5"><C name="c"/></Delay>')


async def test_delay_msec_from_the_blackboard(virtual_time: bool) -> None:
    bb = Blackboard.create()
    bb.set("ms", 20)
    tree, _ = _make('<Delay delay_msec="{ms}"><C name="c"/></Delay>', bb)
    start = anyio.current_time()
    assert await tree.tick_while_running(sleep=None) is SUCCESS
    check_duration(anyio.current_time() - start, 0.02, virtual_time)


async def test_delay_in_a_parallel_wakes_its_quiet_parent(virtual_time: bool) -> None:
    """A waiting Delay is quiet (Parallel skips it); its timer makes it tickable again."""
    tree, _ = _make(
        '<Parallel success_count="2"><Delay delay_msec="30"><C name="c"/></Delay>'
        '<Delay delay_msec="60"><C name="d"/></Delay></Parallel>'
    )
    async with tree:
        start = anyio.current_time()  # before the tick that arms the timers
        assert await tree.tick_exactly_once() is RUNNING
        first, second = tree.root_node.iter_children()
        # A loaded machine can spend the 30 ms (or the 60 ms) inside the first tick itself.
        elapsed = anyio.current_time() - start
        assert first._quiet or elapsed >= 0.03
        assert second._quiet or elapsed >= 0.06
        with anyio.fail_after(10):
            assert await tree.tick_while_running(sleep=None) is SUCCESS
    check_duration(anyio.current_time() - start, 0.06, virtual_time)
