"""Faulty actions and scripts, each with a defined outcome, on asyncio and trio.

* an action that raises -> ``NodeExecutionError`` naming the node's full path, the original
  exception as ``__cause__``; the rest of the tree halted first (cleanups, ``_onHalted``);
* an action that catches the cancellation and keeps awaiting -> ``HaltTimeoutError`` after the
  halt timeout, then its coroutine is closed at its next cancellation (both backends);
* a shielded cleanup longer than the halt timeout -> ``HaltTimeoutError``, the cleanup runs to
  its end, and the scope's exit waits for it;
* an action that blocks the event loop for 100 ms -> the tree completes; everything else on
  the loop, timers included, is late by that much;
* an ``_onHalted`` script that fails -> ``NodeExecutionError`` naming that node, raised after
  every other node was halted and every other ``_onHalted`` ran.

After each, the tree's tasks are cancelled and reaped: on asyncio no task started during the
test is left in ``asyncio.all_tasks()``; on trio the nursery's exit proves it.
"""

from __future__ import annotations

import itertools
import logging
import time
from typing import Any

import anyio
import anyio.abc
import anyio.lowlevel
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import VirtualClock, wrap_main

from ._support import TaskSnapshot, on_asyncio, wrap

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
IDLE = NodeStatus.IDLE

HALT_TIMEOUT = 0.2

#: When a stubborn action is finally let go, so that a halt that waits for it (the defect)
#: ends: 15 halt timeouts, far beyond any scheduling delay. A halt that returns with the valve
#: still shut did not wait for the task.
VALVE = 15 * HALT_TIMEOUT


class Log:
    """What the actions did, in order."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def add(self, line: str) -> None:
        self.lines.append(line)


def make_factory(log: Log) -> aiobt.BehaviorTreeFactory:
    """A factory with ``Long`` (sleeps forever, logs its cleanup), ``Boom`` (raises after a
    checkpoint), ``BoomNow`` (raises before its first suspension), ``SyncBoom`` (a ``def``
    that raises) and ``BadCleanup`` (raises from its cleanup when halted)."""
    factory = aiobt.BehaviorTreeFactory(halt_timeout=HALT_TIMEOUT)

    async def long(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            log.add(f"cleanup {node.name}")
        return True

    async def boom(node: Any) -> bool:
        await anyio.sleep(0.005)
        raise ValueError(f"boom in {node.name}")

    async def boom_now(node: Any) -> bool:
        if node.name:
            raise ValueError(f"boom in {node.name}")
        await anyio.lowlevel.checkpoint()
        return True

    def sync_boom(node: Any) -> bool:
        raise ValueError(f"boom in {node.name}")

    async def bad_cleanup(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            raise ValueError(f"cleanup of {node.name} failed")

    factory.register_simple_action("Long", long)
    factory.register_simple_action("Boom", boom)
    factory.register_simple_action("BoomNow", boom_now)
    factory.register_simple_action("SyncBoom", sync_boom)
    factory.register_simple_action("BadCleanup", bad_cleanup)
    return factory


def all_idle(tree: aiobt.Tree) -> bool:
    return all(node.status is IDLE for node in tree.iter_nodes())


def entries(tree: aiobt.Tree) -> dict[str, object]:
    """Every blackboard entry of every (sub)tree, ``path/key`` for subtrees."""
    result: dict[str, object] = {}
    for info in tree.subtrees:
        prefix = f"{info.instance_name}/" if info.instance_name else ""
        for key in info.blackboard.get_keys():
            if key in info.blackboard:
                result[prefix + key] = info.blackboard.get(key)
    return result


# --------------------------------------------------------------------------------------------
# An action that raises

_RAISING_TREE = """
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Parallel>
      <Long name="long" _onHalted="long_halted := 1"/>
      <Sequence><Long name="inner" _onHalted="inner_halted := 1"/></Sequence>
      <Sleep name="timer" msec="60000" _onHalted="timer_halted := 1"/>
      <SubTree ID="Sub" name="sub"/>
    </Parallel>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Sequence><Sleep msec="10"/><{leaf} name="bad"/></Sequence>
  </BehaviorTree>
</root>
"""


@pytest.mark.parametrize("leaf", ["Boom", "BoomNow", "SyncBoom"])
@pytest.mark.parametrize("driver", ["tick_while_running", "tick_once"])
async def test_action_that_raises(leaf: str, driver: str) -> None:
    log = Log()
    tree = make_factory(log).create_tree_from_text(_RAISING_TREE.format(leaf=leaf))
    snapshot = TaskSnapshot()
    with anyio.fail_after(5), pytest.raises(aiobt.NodeExecutionError) as info:
        if driver == "tick_while_running":
            await tree.tick_while_running(sleep=None)
        else:
            async with tree:
                while await tree.tick_once() is RUNNING:  # noqa: ASYNC110 - polling on purpose
                    await anyio.sleep(0.001)
    await snapshot.assert_none_left()
    error = info.value
    assert error.node_path == "sub/bad"
    assert error.registration_id == leaf
    assert error.node_name == "bad"
    assert str(error) == f"Exception in node 'sub/bad' [{leaf}]: boom in bad"
    assert isinstance(error.__cause__, ValueError)
    assert str(error.__cause__) == "boom in bad"
    # The rest of the tree was halted before the error left: cleanups, then _onHalted.
    assert sorted(log.lines) == ["cleanup inner", "cleanup long"]
    assert entries(tree) == {"long_halted": 1, "inner_halted": 1, "timer_halted": 1}
    assert all_idle(tree)


async def test_action_whose_cleanup_raises() -> None:
    """The cleanup's exception becomes a ``NodeExecutionError`` naming that node, raised by the
    halt once every other node was halted and its ``_onHalted`` run."""
    log = Log()
    tree = make_factory(log).create_tree_from_text(
        wrap(
            '<Parallel><BadCleanup name="bad" _onHalted="bad_halted := 1"/>'
            '<Long name="long" _onHalted="long_halted := 1"/></Parallel>'
        )
    )
    snapshot = TaskSnapshot()
    async with tree:
        assert await tree.tick_once() is RUNNING
        await anyio.sleep(0.01)
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.halt_tree()
        assert all_idle(tree)
    await snapshot.assert_none_left()
    assert info.value.node_path == "bad"
    assert isinstance(info.value.__cause__, ValueError)
    assert log.lines == ["cleanup long"]
    # Every _onHalted ran, the failing node's too (after its failed cleanup).
    assert entries(tree) == {"bad_halted": 1, "long_halted": 1}


# --------------------------------------------------------------------------------------------
# An action that ignores cancellation


class Stubborn:
    """An action that catches every cancellation and keeps awaiting until ``release``."""

    def __init__(self, factory: aiobt.BehaviorTreeFactory, log: Log) -> None:
        self.release = anyio.Event()
        self.ended = anyio.Event()
        self.swallowed = 0

        async def stubborn(node: Any) -> bool:
            try:
                while not self.release.is_set():
                    try:
                        await anyio.sleep(0.01)
                    except anyio.get_cancelled_exc_class():  # noqa: PERF203 - the fault
                        self.swallowed += 1
                log.add("stubborn gave up")
                return True
            finally:
                self.ended.set()

        factory.register_simple_action("Stubborn", stubborn)

    async def release_after(self, seconds: float) -> None:
        await anyio.sleep(seconds)
        self.release.set()


_STUBBORN_TREE = wrap(
    '<Parallel><Long name="long" _onHalted="long_halted := 1"/>'
    '<Stubborn name="stubborn" _onHalted="stubborn_halted := 1"/></Parallel>'
)


async def test_stubborn_action_halt_raises_halt_timeout_error() -> None:
    """The same on both backends: ``halt_tree()`` returns after the halt timeout with
    ``HaltTimeoutError`` naming the node and its task; every ``_onHalted`` ran; the task, given
    up, has its coroutine closed at its next cancellation (its ``finally`` runs), so nothing
    is left running, inside the scope or out of it."""
    log = Log()
    factory = make_factory(log)
    stubborn = Stubborn(factory, log)
    tree = factory.create_tree_from_text(_STUBBORN_TREE)
    snapshot = TaskSnapshot()
    async with anyio.create_task_group() as group:
        group.start_soon(stubborn.release_after, VALVE)
        async with tree:
            assert await tree.tick_once() is RUNNING
            await anyio.sleep(0.02)
            started = time.monotonic()
            with pytest.raises(aiobt.HaltTimeoutError) as info:
                await tree.halt_tree()
            # It waited the halt timeout, then gave up on the task instead of waiting for it.
            assert time.monotonic() - started >= HALT_TIMEOUT
            assert not stubborn.release.is_set()
            assert "'stubborn' [Stubborn]" in str(info.value)
            assert "task \"aiobt action 'stubborn'\"" in str(info.value)
            assert f"halt timeout of {HALT_TIMEOUT:g} s" in str(info.value)
            # The other node was halted and cleaned up; both _onHalted ran, the stubborn
            # node's after its timeout expired.
            assert log.lines == ["cleanup long"]
            assert entries(tree) == {"long_halted": 1, "stubborn_halted": 1}
            assert all_idle(tree)
            assert stubborn.swallowed >= 1
            with anyio.fail_after(1):
                await stubborn.ended.wait()  # closed at its next cancellation
        group.cancel_scope.cancel()
    await snapshot.assert_none_left()
    assert log.lines == ["cleanup long"]  # it never got to "gave up": it was closed


async def test_stubborn_action_exit_raises_halt_timeout_error() -> None:
    """Leaving ``async with tree`` halts what still runs and raises ``HaltTimeoutError`` for
    the stubborn task after one halt timeout, on both backends: its coroutine is closed, so
    the scope exits without waiting for the task to give in."""
    log = Log()
    factory = make_factory(log)
    stubborn = Stubborn(factory, log)
    tree = factory.create_tree_from_text(_STUBBORN_TREE)
    snapshot = TaskSnapshot()
    async with anyio.create_task_group() as group:
        group.start_soon(stubborn.release_after, VALVE)
        with pytest.raises(aiobt.HaltTimeoutError, match=r"'stubborn' \[Stubborn\]"):
            async with tree:
                assert await tree.tick_once() is RUNNING
                await anyio.sleep(0.02)
        assert not stubborn.release.is_set()  # out without waiting for the task to give in
        assert log.lines == ["cleanup long"]
        assert entries(tree) == {"long_halted": 1, "stubborn_halted": 1}
        assert all_idle(tree)
        assert stubborn.ended.is_set()
        group.cancel_scope.cancel()
    await snapshot.assert_none_left()


async def _exit_waits_for_the_valve(valve: float) -> bool:
    """Whether leaving ``async with tree`` (a stubborn task running) waited until the task was
    let go, ``valve`` seconds after the start (so that the test itself cannot hang)."""
    log = Log()
    factory = make_factory(log)
    stubborn = Stubborn(factory, log)
    tree = factory.create_tree_from_text(wrap('<Stubborn name="stubborn"/>'))
    async with anyio.create_task_group() as group:
        group.start_soon(stubborn.release_after, valve)
        try:
            async with tree:
                assert await tree.tick_once() is RUNNING
                await anyio.sleep(0.02)
        except aiobt.HaltTimeoutError:
            pass
        waited = stubborn.release.is_set()
        stubborn.release.set()
        await stubborn.ended.wait()
        group.cancel_scope.cancel()
    return waited


async def test_leaving_the_scope_does_not_hang_on_a_stubborn_task() -> None:
    """Bounded by about the halt timeout, whatever the action does, on both backends."""
    assert not await _exit_waits_for_the_valve(valve=VALVE)


async def test_a_shielded_cleanup_is_never_cut_and_the_scope_waits_for_it() -> None:
    """A cleanup in a shielded scope that outlasts the halt timeout by far: the halt raises
    ``HaltTimeoutError`` after the timeout, the cleanup goes on to its end (never interrupted
    a second time), and leaving the scope waits for it, then says so in a
    ``HaltTimeoutError``: nothing outlives ``async with tree``. The same on both backends."""
    events: list[str] = []
    factory = aiobt.BehaviorTreeFactory(halt_timeout=HALT_TIMEOUT)

    async def careful(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            with anyio.CancelScope(shield=True):
                await anyio.sleep(5 * HALT_TIMEOUT)
                events.append("cleanup finished")
        return True

    factory.register_simple_action("Careful", careful)
    tree = factory.create_tree_from_text(wrap('<Careful name="careful"/>'))
    snapshot = TaskSnapshot()
    with pytest.raises(aiobt.HaltTimeoutError, match="waited for until it ended"):
        async with tree:
            assert await tree.tick_once() is RUNNING
            started = time.monotonic()
            with pytest.raises(aiobt.HaltTimeoutError, match="'careful'"):
                await tree.halt_tree()
            assert events == []
    assert events == ["cleanup finished"]
    assert time.monotonic() - started >= 5 * HALT_TIMEOUT
    await snapshot.assert_none_left()


@pytest.mark.parametrize(
    "anyio_backend",
    [
        pytest.param(VirtualClock().anyio_backend("asyncio", {"debug": True}), id="asyncio"),
        pytest.param(VirtualClock().anyio_backend("trio"), id="trio"),
    ],
)
async def test_the_halt_timeout_bounds_the_whole_halt_not_each_task() -> None:
    """Ten actions ignoring their cancellation, halt timeout 0.2 s: ``halt_tree()`` raises
    after 0.2 s, not 2 s, and names the first. On virtual time, so the duration is exact."""
    factory = aiobt.BehaviorTreeFactory(halt_timeout=0.2)

    async def stubborn(node: Any) -> bool:
        while True:
            try:
                await anyio.sleep(0.01)
            except anyio.get_cancelled_exc_class():  # noqa: PERF203 - the fault under test
                # Keeps awaiting (shielded: a cancelled sleep would return at once and spin,
                # and virtual time only passes while every task waits).
                with anyio.CancelScope(shield=True):
                    await anyio.sleep(0.01)

    factory.register_simple_action("Stubborn", stubborn)
    body = "".join(f'<Stubborn name="s{i}"/>' for i in range(10))
    tree = factory.create_tree_from_text(wrap_main(f"<Parallel>{body}</Parallel>"))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        started = anyio.current_time()
        with pytest.raises(aiobt.HaltTimeoutError, match="'s0'"):
            await tree.halt_tree()
        # Exactly one halt timeout of virtual time; one timeout per task would be 2 s.
        assert anyio.current_time() - started == pytest.approx(0.2, abs=1e-6)


async def test_cancelled_tick_with_a_stubborn_action_lets_the_cancellation_through() -> None:
    """Cancelling ``tick_while_running`` halts the tree; the halt timeout is then not raised:
    the cancellation wins, and reaches the caller."""
    log = Log()
    factory = make_factory(log)
    stubborn = Stubborn(factory, log)
    tree = factory.create_tree_from_text(_STUBBORN_TREE)
    snapshot = TaskSnapshot()
    async with anyio.create_task_group() as group:
        group.start_soon(stubborn.release_after, VALVE)
        with anyio.move_on_after(0.05) as scope:
            await tree.tick_while_running(sleep=None)
        waited_for_the_task = stubborn.release.is_set()
        assert scope.cancelled_caught
        assert entries(tree) == {"long_halted": 1, "stubborn_halted": 1}
        stubborn.release.set()
        await stubborn.ended.wait()
        group.cancel_scope.cancel()
    await snapshot.assert_none_left()
    assert not waited_for_the_task  # the halt timeout bounded the halt the cancellation caused


# --------------------------------------------------------------------------------------------
# An action that blocks the event loop


def make_blocking_factory(log: Log) -> aiobt.BehaviorTreeFactory:
    factory = make_factory(log)

    async def block(node: Any) -> bool:
        await anyio.lowlevel.checkpoint()
        time.sleep(0.1)  # noqa: ASYNC251 - the fault under test
        log.add("blocked")
        return True

    factory.register_simple_action("Block", block)
    return factory


async def heartbeat(beats: list[float]) -> None:
    while True:
        beats.append(time.monotonic())
        await anyio.sleep(0.005)


async def test_action_that_blocks_the_loop_for_100_ms(caplog: pytest.LogCaptureFixture) -> None:
    """The tree completes with its normal outcome; everything else on the loop (timers, other
    tasks) is late by the blocked time, nothing is lost. asyncio's debug mode names the
    culprit in a warning."""
    caplog.set_level(logging.WARNING, logger="asyncio")
    log = Log()
    tree = make_blocking_factory(log).create_tree_from_text(
        wrap('<Parallel><Block name="block"/><Sleep name="timer" msec="20"/></Parallel>')
    )
    beats: list[float] = []
    snapshot = TaskSnapshot()
    async with anyio.create_task_group() as group:
        group.start_soon(heartbeat, beats)
        started = time.monotonic()
        with anyio.fail_after(5):
            assert await tree.tick_while_running(sleep=None) is SUCCESS
        took = time.monotonic() - started
        group.cancel_scope.cancel()
    await snapshot.assert_none_left()
    assert log.lines == ["blocked"]
    # The 20 ms Sleep could only fire after the block: the tree took the block's time.
    assert took >= 0.1
    gaps = [b - a for a, b in itertools.pairwise(beats)]
    assert max(gaps) >= 0.095  # the heartbeat stalled while the loop was blocked
    assert all_idle(tree)
    if on_asyncio():
        assert any("took" in record.getMessage() for record in caplog.records)


async def test_blocking_past_a_timeout_deadline_gives_success_or_failure() -> None:
    """``Timeout msec=30`` around an action that blocks 100 ms: when the loop wakes, both the
    action's end and the deadline are due. asyncio runs the task's completion first
    (SUCCESS); trio may run either first (its scheduler shuffles ready tasks): SUCCESS or
    FAILURE. Either way no error and no task left."""
    log = Log()
    factory = make_blocking_factory(log)
    outcomes: set[NodeStatus] = set()
    snapshot = TaskSnapshot()
    for _ in range(3):
        tree = factory.create_tree_from_text(wrap('<Timeout msec="30"><Block/></Timeout>'))
        with anyio.fail_after(5):
            outcomes.add(await tree.tick_while_running(sleep=None))
        assert all_idle(tree)
    await snapshot.assert_none_left()
    assert outcomes <= {SUCCESS, FAILURE}
    if on_asyncio():
        assert outcomes == {SUCCESS}


# --------------------------------------------------------------------------------------------
# An _onHalted script that fails

_FAILING_ON_HALTED = wrap(
    "<Parallel>"
    '<Long name="a" _onHalted="x = 1"/>'
    '<Long name="b" _onHalted="b_halted := 1"/>'
    '<Sequence><Long name="c" _onHalted="c_halted := 1"/></Sequence>'
    '<Sleep name="timer" msec="60000" _onHalted="timer_halted := 1"/>'
    "</Parallel>"
)


def assert_on_halted_error(error: aiobt.NodeExecutionError) -> None:
    assert error.node_path == "a"
    assert error.registration_id == "Long"
    assert isinstance(error.__cause__, aiobt.ScriptError)
    assert "The blackboard entry [x] doesn't exist" in str(error)


async def test_failing_on_halted_in_halt_tree() -> None:
    log = Log()
    tree = make_factory(log).create_tree_from_text(_FAILING_ON_HALTED)
    snapshot = TaskSnapshot()
    async with tree:
        assert await tree.tick_once() is RUNNING
        await anyio.sleep(0.01)
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.halt_tree()
        assert_on_halted_error(info.value)
        # Every node halted, every cleanup done, every other _onHalted run.
        assert all_idle(tree)
        assert sorted(log.lines) == ["cleanup a", "cleanup b", "cleanup c"]
        assert entries(tree) == {"b_halted": 1, "c_halted": 1, "timer_halted": 1}
        # The tree is still usable.
        assert await tree.tick_once() is RUNNING
        tree.root_blackboard().set("x", 0)  # now the script works
    await snapshot.assert_none_left()
    assert tree.root_blackboard().get("x") == 1


async def test_failing_on_halted_when_leaving_the_scope() -> None:
    """The error leaves ``async with tree`` after the scope closed (every task reaped)."""
    log = Log()
    tree = make_factory(log).create_tree_from_text(_FAILING_ON_HALTED)
    snapshot = TaskSnapshot()
    with pytest.raises(aiobt.NodeExecutionError) as info:
        async with tree:
            assert await tree.tick_once() is RUNNING
            await anyio.sleep(0.01)
    assert_on_halted_error(info.value)
    await snapshot.assert_none_left()
    assert all_idle(tree)
    assert sorted(log.lines) == ["cleanup a", "cleanup b", "cleanup c"]
    assert entries(tree) == {"b_halted": 1, "c_halted": 1, "timer_halted": 1}


async def test_failing_on_halted_when_a_sibling_fails_the_parallel() -> None:
    """A halt caused by the tick itself (Parallel failing): the tick raises the
    ``_onHalted`` error instead of returning FAILURE; the rest is halted as above."""
    log = Log()
    tree = make_factory(log).create_tree_from_text(
        wrap(
            '<Parallel failure_count="1">'
            '<Long name="a" _onHalted="x = 1"/>'
            '<Long name="b" _onHalted="b_halted := 1"/>'
            '<Sequence><Sleep msec="5"/><AlwaysFailure/></Sequence>'
            "</Parallel>"
        )
    )
    snapshot = TaskSnapshot()
    with anyio.fail_after(5), pytest.raises(aiobt.NodeExecutionError) as info:
        await tree.tick_while_running(sleep=None)
    assert_on_halted_error(info.value)
    await snapshot.assert_none_left()
    assert all_idle(tree)
    assert sorted(log.lines) == ["cleanup a", "cleanup b"]
    assert entries(tree) == {"b_halted": 1}


# --------------------------------------------------------------------------------------------
# Many tasks at once


async def test_many_raising_and_running_actions_leave_no_task() -> None:
    log = Log()
    body = "".join(f'<Long name="l{i}"/>' for i in range(200))
    tree = make_factory(log).create_tree_from_text(
        wrap(f'<Parallel>{body}<Boom name="bad"/></Parallel>')
    )
    snapshot = TaskSnapshot()
    with anyio.fail_after(5), pytest.raises(aiobt.NodeExecutionError):
        await tree.tick_while_running(sleep=None)
    await snapshot.assert_none_left()
    assert sorted(log.lines) == sorted(f"cleanup l{i}" for i in range(200))
    assert all_idle(tree)
