"""Precondition: the child runs only if ``if`` is true; ``if`` is checked until it starts."""

from __future__ import annotations

from typing import Any

import pytest

import aiobt
from aiobt import Blackboard, NodeStatus

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap


def _make(
    body: str, bb: Blackboard | None = None, **leaf_returns: list[NodeStatus]
) -> tuple[Any, Leaves]:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    for type_id, returns in leaf_returns.items():
        if type_id.startswith("A"):
            leaves.action(type_id, *returns)
        else:
            leaves.condition(type_id, *returns)
    return factory.create_tree_from_text(wrap(body), bb), leaves


@pytest.mark.parametrize("child", [SUCCESS, FAILURE])
async def test_precondition_true_ticks_the_child(child: NodeStatus) -> None:
    tree, leaves = _make('<Precondition if="1 == 1"><C name="c"/></Precondition>', C=[child])
    async with tree:
        assert await statuses(tree, 2) == [child, child]
    assert leaves["c"].counters() == {"ticks": 2}


@pytest.mark.parametrize(
    ("else_attr", "expected"),
    [
        ("", FAILURE),
        ('else="FAILURE"', FAILURE),
        ('else="SUCCESS"', SUCCESS),
        ('else="SKIPPED"', SKIPPED),
        ('else="RUNNING"', RUNNING),
    ],
)
async def test_precondition_false_returns_else_without_ticking(
    else_attr: str, expected: NodeStatus
) -> None:
    tree, leaves = _make(
        f'<Precondition if="1 == 2" {else_attr}><C name="c"/></Precondition>', C=[SUCCESS]
    )
    async with tree:
        assert await statuses(tree, 2) == [expected, expected]
    assert leaves.counters() == {}


async def test_precondition_false_goes_straight_to_else() -> None:
    """The conformance case precondition_default_else_failure: no RUNNING in between."""
    tree, _ = _make('<Precondition if="1 == 2"><C name="c"/></Precondition>', C=[SUCCESS])
    recorder = Recorder(tree)
    async with tree:
        await tree.tick_exactly_once()
    assert recorder.take() == ["Precondition IDLE->FAILURE", "Precondition FAILURE->IDLE"]


async def test_precondition_else_running_checks_if_on_every_tick() -> None:
    """else="RUNNING": the node waits, re-checking ``if``, until it turns true."""
    bb = Blackboard.create()
    bb.set("ok", False)
    tree, leaves = _make(
        '<Precondition if="ok" else="RUNNING"><C name="c"/></Precondition>', bb, C=[SUCCESS]
    )
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, RUNNING]
        assert leaves.counters() == {}
        bb.set("ok", True)
        assert await tree.tick_exactly_once() is SUCCESS
    assert leaves["c"].counters() == {"ticks": 1}


async def test_precondition_is_checked_while_the_child_runs_and_halts_it_when_false() -> None:
    """Differs from BT.CPP (the seed page ranks above it): ``if`` is checked on every tick;
    BT.CPP 4.10 would let the started child run to its end."""
    bb = Blackboard.create()
    bb.set("ok", True)
    tree, leaves = _make(
        '<Precondition if="ok"><A name="a"/></Precondition>', bb, A=[RUNNING, RUNNING, SUCCESS]
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_exactly_once() is RUNNING
        bb.set("ok", False)
        assert await tree.tick_exactly_once() is FAILURE  # halted, then `else`
        assert tree.root_node.status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 1, "halts": 1}


async def test_precondition_else_running_pauses_by_halting_and_restarts_the_child() -> None:
    """The seed's battery pattern: when ``battery_ok`` drops, MoveToGoal is halted and the
    node stays RUNNING; when it is back, MoveToGoal starts again."""
    bb = Blackboard.create()
    bb.set("battery_ok", True)
    tree, leaves = _make(
        '<ReactiveSequence><AlwaysSuccess/><Precondition if="battery_ok" else="RUNNING">'
        '<A name="move" _onHalted="halted := 1"/></Precondition></ReactiveSequence>',
        bb,
        A=[RUNNING, RUNNING, SUCCESS],
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        bb.set("battery_ok", False)
        assert await statuses(tree, 2) == [RUNNING, RUNNING]
        assert bb.get("halted") == 1
        bb.set("battery_ok", True)
        assert await statuses(tree, 2) == [RUNNING, SUCCESS]
    assert leaves["move"].counters() == {"starts": 2, "runs": 1, "halts": 1}


async def test_precondition_halt_clears_child_started_so_if_is_checked_again() -> None:
    """Differs from BT.CPP (spec README): the halt clears it; BT.CPP would tick the child."""
    bb = Blackboard.create()
    bb.set("ok", True)
    tree, leaves = _make('<Precondition if="ok"><A name="a"/></Precondition>', bb, A=[RUNNING])
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        bb.set("ok", False)
        assert await tree.tick_exactly_once() is FAILURE
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}


async def test_precondition_halted_by_a_reactive_parent_checks_if_again() -> None:
    """A ReactiveSequence halts the Precondition when an earlier child fails."""
    bb = Blackboard.create()
    bb.set("ok", True)
    bb.set("go", True)
    tree, leaves = _make(
        '<ReactiveSequence><ScriptCondition code="go"/>'
        '<Precondition if="ok"><A name="a"/></Precondition></ReactiveSequence>',
        bb,
        A=[RUNNING],
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        bb.set("go", False)
        assert await tree.tick_exactly_once() is FAILURE  # the Precondition is halted
        bb.set("go", True)
        bb.set("ok", False)
        assert await tree.tick_exactly_once() is FAILURE  # `if` checked again
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}


async def test_precondition_skipped_child_ends_the_run_so_if_is_checked_again() -> None:
    """Differs from BT.CPP, where the child still counts as started and is ticked without
    checking ``if``: the node ends IDLE after SKIPPED, its run is over."""
    bb = Blackboard.create()
    bb.set("ok", True)
    bb.set("skip", True)
    tree, leaves = _make(
        '<Precondition if="ok"><C name="c" _skipIf="skip"/></Precondition>', bb, C=[SUCCESS]
    )
    async with tree:
        assert await tree.tick_exactly_once() is SKIPPED
        assert tree.root_node.status is IDLE
        bb.set("ok", False)
        bb.set("skip", False)
        assert await tree.tick_exactly_once() is FAILURE
    assert leaves.counters() == {}


async def test_precondition_skipped_in_a_sequence_checks_if_on_the_next_run() -> None:
    bb = Blackboard.create()
    bb.set("ok", True)
    bb.set("skip", True)
    tree, leaves = _make(
        '<Sequence><Precondition if="ok"><C name="c" _skipIf="skip"/></Precondition>'
        "<AlwaysSuccess/></Sequence>",
        bb,
        C=[SUCCESS],
    )
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS  # skipped; the Sequence completes
        bb.set("ok", False)
        bb.set("skip", False)
        assert await tree.tick_exactly_once() is FAILURE  # a new run checks `if`
    assert leaves.counters() == {}


def test_precondition_syntax_error_in_if_fails_the_load() -> None:
    with pytest.raises(aiobt.ScriptSyntaxError):
        _make('<Precondition if="1 +"><C name="c"/></Precondition>', C=[SUCCESS])


def test_precondition_missing_if_fails_the_load() -> None:
    with pytest.raises(aiobt.LogicError, match=r"Missing parameter \[if\] in Precondition"):
        _make('<Precondition else="FAILURE"><C name="c"/></Precondition>', C=[SUCCESS])


async def test_precondition_bad_else_is_a_tick_error() -> None:
    """BT.CPP gives NodeStatus ports no load-time converter: the error comes when ticked."""
    tree, leaves = _make(
        '<Precondition if="true" else="MAYBE"><C name="c"/></Precondition>', C=[SUCCESS]
    )
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == "Missing parameter [else] in Precondition"
    assert leaves.counters() == {}


async def test_precondition_else_idle_is_an_error_only_when_used() -> None:
    tree, _ = _make('<Precondition if="ok" else="IDLE"><C name="c"/></Precondition>', C=[SUCCESS])
    async with tree:
        bb = tree.root_blackboard()
        bb.set("ok", True)
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("ok", False)
        with pytest.raises(aiobt.NodeExecutionError, match="not allowed to set manually"):
            await tree.tick_exactly_once()


async def test_precondition_if_must_give_a_boolean() -> None:
    tree, _ = _make('<Precondition if="2"><C name="c"/></Precondition>', C=[SUCCESS])
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError, match="Implicit casting to bool"):
            await tree.tick_exactly_once()


async def test_precondition_else_from_the_blackboard_is_read_every_tick() -> None:
    bb = Blackboard.create()
    bb.set("e", "SUCCESS")
    tree, _ = _make(
        '<Precondition if="false" else="{e}"><C name="c"/></Precondition>', bb, C=[SUCCESS]
    )
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("e", "SKIPPED")
        assert await tree.tick_exactly_once() is SKIPPED


async def test_precondition_if_from_the_blackboard_is_parsed_again_when_it_changes() -> None:
    bb = Blackboard.create()
    bb.set("cond", "1 == 2")
    tree, leaves = _make('<Precondition if="{cond}"><C name="c"/></Precondition>', bb, C=[SUCCESS])
    async with tree:
        assert await tree.tick_exactly_once() is FAILURE
        bb.set("cond", "1 == 1")
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("cond", "1 +")
        with pytest.raises(aiobt.NodeExecutionError):
            await tree.tick_exactly_once()
    assert leaves["c"].counters() == {"ticks": 1}


def test_precondition_if_from_an_empty_entry_fails_the_load() -> None:
    """As in BT.CPP, the script is read when the tree is created."""
    with pytest.raises(aiobt.LogicError, match=r"Missing parameter \[if\] in Precondition"):
        _make('<Precondition if="{cond}"><C name="c"/></Precondition>', C=[SUCCESS])


def test_precondition_if_from_the_blackboard_with_a_syntax_error_fails_the_load() -> None:
    bb = Blackboard.create()
    bb.set("cond", "1 +")
    with pytest.raises(aiobt.ScriptSyntaxError):
        _make('<Precondition if="{cond}"><C name="c"/></Precondition>', bb, C=[SUCCESS])


async def test_precondition_halt_halts_the_running_child() -> None:
    tree, leaves = _make('<Precondition if="true"><A name="a"/></Precondition>', A=[RUNNING])
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert leaves["a"].status is IDLE
        assert tree.root_node.status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}
