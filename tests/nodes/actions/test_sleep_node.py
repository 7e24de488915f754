"""Sleep: RUNNING until a timer on the tree's event loop fires, then SUCCESS; no threads.

Timing runs on trio's ``MockClock(autojump_threshold=0)``: virtual time jumps to the next
deadline as soon as every task is blocked, so durations are exact and the tests are fast.
On asyncio only lower bounds are checked (the loop may fire up to one clock tick early, see
``tests/timing.py``), never upper bounds of real time.
"""

from __future__ import annotations

import threading

import anyio
import pytest

import aiobt
from aiobt import Blackboard, NodeExecutionError, NodeStatus
from aiobt.nodes.actions import SleepNode
from tests.timing import EARLY, anyio_backend, check_duration, virtual_time

__all__ = ("anyio_backend", "virtual_time")  # the fixtures this module uses

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
IDLE = NodeStatus.IDLE

# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = pytest.mark.anyio


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def make_tree(body: str, bb: Blackboard | None = None) -> aiobt.Tree:
    tree: aiobt.Tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(body), bb)
    return tree


async def test_sleep_zero_succeeds_in_the_first_tick(virtual_time: bool) -> None:
    tree = make_tree('<Sleep msec="0"/>')
    async with tree:
        start = anyio.current_time()
        assert await tree.tick_exactly_once() is SUCCESS
        check_duration(anyio.current_time() - start, 0.0, virtual_time)  # no wait at all


async def test_sleep_is_running_until_the_timer_fires(virtual_time: bool) -> None:
    tree = make_tree('<Sleep msec="50"/>')
    async with tree:
        start = anyio.current_time()
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_exactly_once() is RUNNING
        await anyio.sleep(0.03)
        assert await tree.tick_exactly_once() is RUNNING
        await anyio.sleep(0.03)
        assert await tree.tick_exactly_once() is SUCCESS
        assert anyio.current_time() - start >= 0.05 - EARLY
        # The node is IDLE again: the next tick starts a new sleep.
        assert await tree.tick_exactly_once() is RUNNING


async def test_sleep_timer_wakes_the_tree(virtual_time: bool) -> None:
    """With ``sleep=None`` the loop waits for wake-ups only: the timer must emit one."""
    tree = make_tree('<Sleep msec="50"/>')
    with anyio.fail_after(10):
        start = anyio.current_time()
        assert await tree.tick_while_running(sleep=None) is SUCCESS
    check_duration(anyio.current_time() - start, 0.05, virtual_time)


async def test_sleep_with_tick_while_running_takes_msec(virtual_time: bool) -> None:
    """Spec §9.5 item 67: Sleep 50 under tickWhileRunning succeeds after about 50 ms."""
    tree = make_tree('<Sleep msec="50"/>')
    start = anyio.current_time()
    assert await tree.tick_while_running() is SUCCESS
    check_duration(anyio.current_time() - start, 0.05, virtual_time)


async def test_sleep_msec_from_blackboard(virtual_time: bool) -> None:
    bb = Blackboard.create()
    bb.set("ms", 20)
    tree = make_tree('<Sleep msec="{ms}"/>', bb)
    start = anyio.current_time()
    assert await tree.tick_while_running() is SUCCESS
    check_duration(anyio.current_time() - start, 0.02, virtual_time)


async def test_sleep_halt_cancels_the_timer_and_restarts_in_full(virtual_time: bool) -> None:
    tree = make_tree('<Sleep msec="50"/>')
    node = tree.root_node
    assert isinstance(node, SleepNode)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        timer = node._timer
        assert timer is not None
        await anyio.sleep(0.03)
        await tree.halt_tree()
        assert node.status is IDLE
        assert timer.cancelled
        assert node._timer is None
        await anyio.sleep(0.1)
        assert tree._context.wake_flag is False  # the cancelled timer never fired
        restart = anyio.current_time()
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_while_running() is SUCCESS
    check_duration(anyio.current_time() - restart, 0.05, virtual_time)


async def test_sleep_leaving_the_tree_scope_cancels_the_timer() -> None:
    tree = make_tree('<Sleep msec="1000"/>')
    node = tree.root_node
    assert isinstance(node, SleepNode)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        timer = node._timer
    assert timer is not None and timer.cancelled
    assert node.status is IDLE


async def test_sleep_uses_no_thread() -> None:
    threads = threading.active_count()
    tree = make_tree('<Sleep msec="30"/>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert threading.active_count() == threads
        assert await tree.tick_while_running() is SUCCESS


@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        ('<Sleep msec="{ms}"/>', "Missing parameter [msec] in SleepNode"),
        ('<Sleep msec="-1"/>', "Invalid [msec] in SleepNode"),
    ],
)
async def test_sleep_bad_msec_fails_the_tick(body: str, fragment: str) -> None:
    tree = make_tree(body)
    async with tree:
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert fragment in str(info.value)


def test_sleep_msec_that_is_not_a_number_is_a_load_error() -> None:
    with pytest.raises(aiobt.PortError, match='The port with name "msec" and value "abc"'):
        make_tree('<Sleep msec="abc"/>')


async def test_ten_thousand_sleeps_under_one_parallel_finish_quickly(virtual_time: bool) -> None:
    """10,000 timers cost 10,000 heap entries and no thread (BT.CPP starts one per Sleep):
    the whole run lasts its 10 ms of sleep. How fast it is, is benchmarks/bench_concurrency.py's
    business, not a test's."""
    count = 10_000
    factory = aiobt.BehaviorTreeFactory()
    sleeps = '<Sleep msec="10"/>' * count
    tree = factory.create_tree_from_text(wrap(f'<Parallel success_count="-1">{sleeps}</Parallel>'))
    before = set(threading.enumerate())  # threads of earlier tests may end meanwhile
    start_virtual = anyio.current_time()
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert len(tree._context.timers) == count
        assert set(threading.enumerate()) - before == set()
        assert await tree.tick_while_running() is SUCCESS
    check_duration(anyio.current_time() - start_virtual, 0.01, virtual_time)
