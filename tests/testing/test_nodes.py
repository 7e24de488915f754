"""Scripted leaves: the cursor semantics of the conformance cases, counters, registration."""

from __future__ import annotations

from typing import Any

import anyio
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import (
    Counters,
    ScriptedAction,
    ScriptedCondition,
    ScriptedCoroAction,
    ScriptedSyncAction,
    Step,
    VirtualClock,
    register_scripted,
    wrap_main,
)

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


async def test_scripted_action_takes_the_next_status_per_call_and_repeats_the_last() -> None:
    factory = aiobt.BehaviorTreeFactory()
    move = register_scripted(factory, "Move", ScriptedAction, returns=[RUNNING, RUNNING, SUCCESS])
    tree = factory.create_tree_from_text(wrap_main("<Move/>"))
    async with tree:
        statuses = [await tree.tick_exactly_once() for _ in range(3)]
        assert statuses == [RUNNING, RUNNING, SUCCESS]
        assert move["Move"].counters == Counters(starts=1, runs=2, ticks=3)
        # A new start takes the next item: the last one, repeated.
        assert await tree.tick_exactly_once() is SUCCESS
    assert move["Move"].counters == Counters(starts=2, runs=2, ticks=4)


async def test_scripted_action_cursor_is_not_rewound_by_a_halt() -> None:
    factory = aiobt.BehaviorTreeFactory()
    move = register_scripted(
        factory, "Move", ScriptedAction, returns=["RUNNING", "RUNNING", "FAILURE"]
    )
    tree = factory.create_tree_from_text(wrap_main("<Move/>"))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert move.only.counters == Counters(starts=1, ticks=1, halts=1, cleanups=1)
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_exactly_once() is FAILURE
    assert move.only.counters == Counters(starts=2, runs=1, ticks=3, halts=1, cleanups=1)


async def test_scripted_condition_and_sync_action_count_ticks() -> None:
    factory = aiobt.BehaviorTreeFactory()
    ready = register_scripted(factory, "Ready", ScriptedCondition, returns=[FAILURE, SUCCESS])
    beep = register_scripted(factory, "Beep", ScriptedSyncAction)
    tree = factory.create_tree_from_text(wrap_main("<Sequence><Ready/><Beep/></Sequence>"))
    async with tree:
        assert await tree.tick_once() is FAILURE
        assert await tree.tick_once() is SUCCESS
        assert await tree.tick_once() is SUCCESS
    assert ready.only.counters == Counters(ticks=3)
    assert beep.only.counters == Counters(starts=2, ticks=2)


async def test_scripted_coro_action_awaits_each_step_then_ends_as_it_says(
    virtual_clock: VirtualClock,
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    drive = register_scripted(
        factory, "Drive", ScriptedCoroAction, steps=[(0.5, FAILURE), Step(2.0, SUCCESS)]
    )
    tree = factory.create_tree_from_text(
        wrap_main('<RetryUntilSuccessful num_attempts="3"><Drive/></RetryUntilSuccessful>')
    )
    started = virtual_clock.current_time()
    assert await tree.run() is SUCCESS
    assert virtual_clock.current_time() - started == pytest.approx(2.5)
    counters = drive.only.counters
    assert (counters.starts, counters.halts, counters.cleanups) == (2, 0, 0)
    assert counters.ticks == counters.starts + counters.runs


async def test_scripted_coro_action_raises_the_exception_of_its_step() -> None:
    factory = aiobt.BehaviorTreeFactory()
    register_scripted(factory, "Plan", ScriptedCoroAction, steps=[(0.1, ValueError("no path"))])
    tree = factory.create_tree_from_text(wrap_main("<Plan/>"))
    with pytest.raises(aiobt.NodeExecutionError, match="no path"):
        await tree.run()


async def test_scripted_coro_action_cleanup_takes_its_time_before_on_halted(
    virtual_clock: VirtualClock,
) -> None:
    """Halted at 1 s, the cleanup takes 0.25 s more, then ``_onHalted`` runs."""
    factory = aiobt.BehaviorTreeFactory()
    drive = register_scripted(
        factory, "Drive", ScriptedCoroAction, steps=[(10.0, SUCCESS)], cleanup=0.25
    )
    tree = factory.create_tree_from_text(wrap_main('<Drive _onHalted="halted := true"/>'))
    async with tree:
        assert await tree.tick_once() is RUNNING
        await anyio.sleep(1.0)
        started = virtual_clock.current_time()
        await tree.halt_tree()
        assert virtual_clock.current_time() - started == pytest.approx(0.25)
        assert drive.only.cleanups == 1
    counters = drive.only.counters
    assert (counters.starts, counters.halts, counters.cleanups) == (1, 1, 1)
    assert tree.root_blackboard().get("halted") == 1  # `true` is 1.0 in scripts


def test_register_scripted_refuses_what_is_not_a_scripted_leaf() -> None:
    factory = aiobt.BehaviorTreeFactory()
    with pytest.raises(aiobt.RegistrationError, match=r"needs one of ScriptedAction, "):
        register_scripted(factory, "X", aiobt.SyncActionNode)  # type: ignore[type-var]


@pytest.mark.parametrize(
    ("node_class", "options", "error", "match"),
    [
        (ScriptedAction, {"returns": []}, ValueError, "at least one status"),
        (ScriptedAction, {"returns": ["WALKING"]}, ValueError, "expected a NodeStatus or one of"),
        (ScriptedAction, {"returns": "SUCCESS"}, TypeError, "must be a sequence of statuses"),
        (ScriptedCondition, {"returns": [RUNNING]}, ValueError, "may return SUCCESS, FAILURE"),
        (ScriptedCoroAction, {"steps": [(1.0, RUNNING)]}, ValueError, "a step is"),
        (ScriptedCoroAction, {"steps": [(-1.0, SUCCESS)]}, ValueError, "a step is"),
        (ScriptedCoroAction, {"steps": (1.0, SUCCESS)}, TypeError, "sequence of steps"),
        (ScriptedCoroAction, {"cleanup": -1}, ValueError, "cleanup must be >= 0"),
        (ScriptedAction, {"steps": []}, TypeError, "unexpected keyword argument"),
    ],
)
def test_register_scripted_checks_the_options_at_once(
    node_class: type[ScriptedAction | ScriptedCondition | ScriptedCoroAction],
    options: dict[str, Any],
    error: type[Exception],
    match: str,
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    with pytest.raises(error, match=match):
        register_scripted(factory, "X", node_class, **options)
    assert "X" not in factory.registered_ids()


def test_register_scripted_refuses_a_taken_id() -> None:
    factory = aiobt.BehaviorTreeFactory()
    with pytest.raises(aiobt.RegistrationError, match=r"ID \[Sequence\] already registered"):
        register_scripted(factory, "Sequence", ScriptedAction)


def test_handle_finds_instances_by_name_latest_first() -> None:
    factory = aiobt.BehaviorTreeFactory()
    move = register_scripted(factory, "Move", ScriptedAction, ports=[aiobt.input_port("goal")])
    xml = wrap_main('<Sequence><Move name="a" goal="x"/><Move name="b"/></Sequence>')
    first = factory.create_tree_from_text(xml)
    second = factory.create_tree_from_text(xml)
    assert len(move) == 4
    assert [node.name for node in move] == ["a", "b", "a", "b"]
    assert move["a"] is move.all("a")[1]
    assert move["a"] in list(second.iter_nodes())
    assert move.all("a")[0] in list(first.iter_nodes())
    with pytest.raises(
        KeyError, match=r"no instance named 'c' of \[Move\] was built \(built: \['a', 'b'\]\)"
    ):
        move["c"]
    with pytest.raises(LookupError, match=r"\[Move\] has 4 instances, not one"):
        _ = move.only
    move.clear()
    assert not move.all()


async def test_scripted_leaves_default_to_success() -> None:
    factory = aiobt.BehaviorTreeFactory()
    register_scripted(factory, "A", ScriptedAction)
    register_scripted(factory, "B", ScriptedCondition)
    register_scripted(factory, "C", ScriptedCoroAction)
    register_scripted(factory, "D", ScriptedSyncAction)
    tree = factory.create_tree_from_text(wrap_main("<Sequence><A/><B/><C/><D/></Sequence>"))
    with anyio.fail_after(1):
        assert await tree.run() is SUCCESS
