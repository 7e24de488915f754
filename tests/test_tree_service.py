"""A tree embedded in a service: the run handle, halting or ticking from other tasks, the
change stream, logging, timestamps, parameter checks and the timer heap's size. Every async
test runs on asyncio and trio."""

from __future__ import annotations

import logging
import time
from typing import Any

import anyio
import anyio.lowlevel
import anyio.to_thread
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.observers import LoggingObserver, StatusChange
from aiobt.testing import VirtualClock, wrap_main
from tests.loop_probe import recorded_io_waits

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


def make_factory(events: list[str]) -> aiobt.BehaviorTreeFactory:
    """``Work`` takes ``seconds`` (a port, default 0.05) then succeeds; ``Forever`` runs until
    halted; both log their end. ``Boom`` raises."""
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> bool:
        await anyio.sleep(0.05)
        events.append(f"{node.name} done")
        return True

    async def forever(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            events.append(f"{node.name} cleaned")
        return True

    async def boom(node: Any) -> bool:
        await anyio.sleep(0.01)
        raise RuntimeError("boom")

    factory.register_simple_action("Work", work)
    factory.register_simple_action("Forever", forever)
    factory.register_simple_action("Boom", boom)
    return factory


class TestRunHandle:
    async def test_wait_gives_the_final_status(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(wrap_main('<Work name="w"/>'))
        async with anyio.create_task_group() as group:
            handle = await tree.start(group)
            assert not handle.done
            assert await handle.wait() is SUCCESS
        assert handle.done and handle.status is SUCCESS and not handle.cancelled
        assert tree.status is SUCCESS and tree.last_result is SUCCESS
        assert tree.root_node.status is IDLE  # the root resets; tree.status keeps it
        assert events == ["w done"]

    async def test_cancel_halts_the_tree_and_wait_gives_idle(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(
            wrap_main('<Forever name="f" _onHalted="halted := true"/>')
        )
        async with anyio.create_task_group() as group:
            handle = await tree.start(group)
            await anyio.sleep(0.01)
            handle.cancel()
            assert await handle.wait() is IDLE
        assert handle.cancelled and handle.exception is None
        assert events == ["f cleaned"]
        assert tree.root_blackboard().get("halted") == 1

    async def test_an_exception_ends_the_run_not_the_task_group(self) -> None:
        events: list[str] = []
        factory = make_factory(events)
        failing = factory.create_tree_from_text(wrap_main('<Boom name="b"/>'))
        working = factory.create_tree_from_text(wrap_main('<Work name="w"/>'))
        async with anyio.create_task_group() as group:
            bad = await failing.start(group)
            good = await working.start(group)
            with pytest.raises(aiobt.NodeExecutionError, match="boom"):
                await bad.wait()
            assert await good.wait() is SUCCESS
        assert isinstance(bad.exception, aiobt.NodeExecutionError)
        assert not bad.cancelled


class TestDrivenByOneTask:
    async def test_halt_tree_from_another_task_makes_run_return_idle(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(
            wrap_main('<Forever name="f" _onHalted="halted := true"/>')
        )
        result: list[NodeStatus] = []
        async with tree, anyio.create_task_group() as group:

            async def drive() -> None:
                result.append(await tree.run())

            group.start_soon(drive)
            await anyio.sleep(0.01)
            with anyio.fail_after(5):
                await tree.halt_tree()
            assert events == ["f cleaned"]
        assert result == [IDLE]
        assert tree.status is IDLE
        assert tree.root_blackboard().get("halted") == 1

    async def test_halt_tree_from_another_task_with_a_polling_root(self) -> None:
        """A root that is never quiet (polled every 10 ms): the halt is not undone."""
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(
            wrap_main(
                '<ReactiveSequence><ScriptCondition code="true"/><Forever name="f"/>'
                "</ReactiveSequence>"
            )
        )
        result: list[NodeStatus] = []
        async with tree, anyio.create_task_group() as group:

            async def drive() -> None:
                result.append(await tree.run(sleep=0.01))

            group.start_soon(drive)
            await anyio.sleep(0.05)
            with anyio.fail_after(5):
                await tree.halt_tree()
        assert result == [IDLE]
        assert events == ["f cleaned"]

    async def test_a_second_task_ticking_is_refused(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(wrap_main('<Work name="w"/>'))
        async with tree, anyio.create_task_group() as group:
            group.start_soon(tree.run)
            await anyio.sleep(0.01)
            with pytest.raises(aiobt.TreeStateError, match="already being ticked"):
                await tree.tick_once()
            with pytest.raises(aiobt.TreeStateError, match="already being ticked"):
                await tree.run()
        assert events == ["w done"]  # ran once, not twice

    async def test_an_action_awaiting_its_own_tree_is_refused(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        holder: dict[str, aiobt.Tree] = {}

        async def recurse(node: Any) -> bool:
            await anyio.lowlevel.checkpoint()
            await holder["tree"].run()
            return True

        factory.register_simple_action("Recurse", recurse)
        tree = holder["tree"] = factory.create_tree_from_text(wrap_main("<Recurse/>"))
        with pytest.raises(aiobt.NodeExecutionError) as info:
            with anyio.fail_after(5):
                await tree.run()
        assert isinstance(info.value.__cause__, aiobt.TreeStateError)

    async def test_another_thread_ticking_an_open_tree_is_refused(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(wrap_main('<Work name="w"/>'))
        async with tree:

            def other_thread() -> None:
                anyio.run(tree.tick_exactly_once)

            with pytest.raises(aiobt.TreeStateError, match="another thread"):
                await anyio.to_thread.run_sync(other_thread)


class TestChanges:
    async def test_changes_stream_every_transition_in_order(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(
            wrap_main('<Sequence><Work name="a"/><Work name="b"/></Sequence>')
        )
        async with tree.changes() as changes:
            assert await tree.run() is SUCCESS
            seen: list[str] = []
            while (change := changes.receive_nowait()) is not None:
                assert isinstance(change, StatusChange)
                seen.append(f"{change.path} {change.previous.name}->{change.status.name}")
        assert seen == [
            "Sequence::1 IDLE->RUNNING",
            "a IDLE->RUNNING",
            "a RUNNING->SUCCESS",
            "b IDLE->RUNNING",
            "b RUNNING->SUCCESS",
            "a SUCCESS->IDLE",
            "b SUCCESS->IDLE",
            "Sequence::1 RUNNING->SUCCESS",
            "Sequence::1 SUCCESS->IDLE",
        ]
        assert changes.dropped == 0

    async def test_a_reader_awaits_changes_and_the_stream_ends_when_closed(self) -> None:
        events: list[str] = []
        tree = make_factory(events).create_tree_from_text(wrap_main('<Work name="w"/>'))
        got: list[str] = []
        async with anyio.create_task_group() as group:
            changes = tree.changes()

            async def read() -> None:
                got.extend([f"{change.path}:{change.status.name}" async for change in changes])

            group.start_soon(read)
            assert await tree.run() is SUCCESS
            await changes.aclose()
        assert got == ["w:RUNNING", "w:SUCCESS", "w:IDLE"]

    async def test_a_slow_reader_loses_the_oldest_changes_and_is_told(self) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap_main('<Repeat num_cycles="10"><AlwaysSuccess/></Repeat>')
        )
        async with tree.changes(max_buffer=5) as changes:
            assert await tree.run() is SUCCESS
            kept = []
            while (change := changes.receive_nowait()) is not None:
                kept.append(change)
        assert len(kept) == 5
        assert changes.dropped > 0
        assert kept[-1].path == "Repeat::1" and kept[-1].status is IDLE

    async def test_logging_observer(self, caplog: pytest.LogCaptureFixture) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysFailure/>"))
        caplog.set_level(logging.DEBUG, logger="aiobt.tree")
        with LoggingObserver(tree):
            assert await tree.run() is FAILURE
        messages = [(record.levelno, record.getMessage()) for record in caplog.records]
        assert messages == [
            (logging.INFO, "AlwaysFailure::1 IDLE -> FAILURE"),
            (logging.DEBUG, "AlwaysFailure::1 FAILURE -> IDLE"),
        ]
        assert caplog.records[0].bt_id == "AlwaysFailure"  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "anyio_backend",
    [
        pytest.param(VirtualClock().anyio_backend("asyncio", {"debug": True}), id="asyncio"),
        pytest.param(VirtualClock().anyio_backend("trio"), id="trio"),
    ],
)
async def test_observer_timestamps_follow_virtual_time() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main('<Sleep msec="10000"/>'))
    with recorded_io_waits() as waits:
        async with tree.changes() as changes:
            assert await tree.run() is SUCCESS
            first = changes.receive_nowait()
            second = changes.receive_nowait()
    assert first is not None and second is not None
    assert second.timestamp - first.timestamp == pytest.approx(10.0, abs=1e-3)
    assert waits and set(waits) == {0}  # virtual seconds: the loop never waited in real time
    assert abs(first.timestamp - time.time()) < 60  # anchored to the wall clock


class TestParameters:
    @pytest.mark.parametrize("bad", [float("nan"), -1.0])
    def test_halt_timeout_is_checked(self, bad: float) -> None:
        with pytest.raises(ValueError, match="halt_timeout must be a number of seconds >= 0"):
            aiobt.BehaviorTreeFactory(halt_timeout=bad)
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
        with pytest.raises(ValueError, match="halt_timeout"):
            tree.halt_timeout = bad

    async def test_sleep_nan_is_refused(self) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
        with pytest.raises(ValueError, match="sleep must be a number of seconds or None"):
            await tree.tick_while_running(sleep=float("nan"))


class TestTimerHeap:
    async def test_cancelled_timeouts_do_not_pile_up(self) -> None:
        """A one-hour Timeout around a fast child, run 5,000 times: the heap stays small
        (it held every cancelled entry until its deadline: 50,000 runs were 8.6 MB)."""
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap_main(
                '<Repeat num_cycles="5000"><Timeout msec="3600000"><AlwaysSuccess/></Timeout>'
                "</Repeat>"
            )
        )
        async with tree:
            assert await tree.tick_while_running(sleep=None) is SUCCESS
            assert tree._context.timers.entries <= 2 * 64 + 2

    async def test_sleeps_halted_by_a_reactive_parent_do_not_pile_up(self) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap_main(
                '<ReactiveSequence><Script code="on := !on"/><ScriptCondition code="on"/>'
                '<Sleep msec="3600000"/></ReactiveSequence>'
            )
        )
        tree.root_blackboard().set("on", False)
        async with tree:
            for _ in range(4000):
                await tree.tick_exactly_once()
            assert tree._context.timers.entries <= 2 * 64 + 2


WAKE_TREE = wrap_main('<ReactiveSequence><Count/><Sleep msec="20"/><Act/></ReactiveSequence>')


def _count_on_btcpp() -> dict[str, int]:
    bt: Any = pytest.importorskip("behaviortreepy")
    theirs = {"count": 0}
    running = bt.NodeStatus.RUNNING

    def count_theirs(node: Any) -> Any:
        theirs["count"] += 1
        return bt.NodeStatus.SUCCESS

    factory = bt.BehaviorTreeFactory()
    factory.register_simple_condition("Count", count_theirs)
    factory.register_simple_stateful_action(
        "Act", lambda node: running, lambda node: running, lambda node: None
    )
    tree = factory.create_tree_from_text(WAKE_TREE)
    tree.tick_exactly_once()
    time.sleep(0.1)
    tree.tick_once()
    tree.halt_tree()
    return theirs


@pytest.mark.oracle
async def test_a_wake_up_emitted_before_tick_once_is_kept_as_in_btcpp() -> None:
    """Sleep's timer fires between two calls; the next ``tick_once()`` ticks, then once more
    for that wake-up (BT.CPP keeps it; aiobt dropped it): ``Count`` is ticked 1 + 2 times."""
    theirs = _count_on_btcpp()

    mine = {"count": 0}

    class Count(aiobt.ConditionNode):
        def tick(self) -> NodeStatus:
            mine["count"] += 1
            return SUCCESS

    events: list[str] = []
    ours = make_factory(events)
    ours.register_node_type("Count", Count)

    async def act(node: Any) -> bool:
        await anyio.sleep_forever()
        return True

    ours.register_simple_action("Act", act)
    our_tree = ours.create_tree_from_text(WAKE_TREE)
    async with our_tree:
        await our_tree.tick_exactly_once()
        await anyio.sleep(0.1)
        await our_tree.tick_once()
    assert mine == theirs == {"count": 3}


class TestReplace:
    async def test_replace_halts_the_running_tree_and_carries_the_blackboard(self) -> None:
        events: list[str] = []
        factory = make_factory(events)
        old = factory.create_tree_from_text(
            wrap_main(
                '<Sequence><Script code="laps := 3; name := &apos;a&apos;"/>'
                '<Forever name="f" _onHalted="halted := true"/></Sequence>'
            )
        )
        new = factory.create_tree_from_text(wrap_main('<Script code="laps := laps + 1"/>'))
        result: list[NodeStatus] = []
        async with old, anyio.create_task_group() as group:

            async def drive() -> None:
                result.append(await old.run())

            group.start_soon(drive)
            await anyio.sleep(0.01)
            with anyio.fail_after(5):
                refused = await old.replace(new)
        assert result == [IDLE]  # the old run returned, halted
        assert events == ["f cleaned"]
        assert refused == []
        assert await new.run() is SUCCESS
        bb = new.root_blackboard()
        assert bb.get("laps") == 4 and bb.get("name") == "a" and bb.get("halted") == 1

    async def test_values_the_new_tree_refuses_are_reported(self) -> None:
        factory = aiobt.BehaviorTreeFactory()
        old = factory.create_tree_from_text(wrap_main('<Script code="n := &apos;text&apos;"/>'))
        assert await old.run() is SUCCESS
        new = factory.create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
        new.root_blackboard().set("n", 1)  # an int entry: it refuses a string
        assert await old.replace(new) == ["n"]
        assert new.root_blackboard().get("n") == 1

    async def test_replace_with_itself_is_refused(self) -> None:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
        with pytest.raises(ValueError, match="needs another tree"):
            await tree.replace(tree)
