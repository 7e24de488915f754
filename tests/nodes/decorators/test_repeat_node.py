"""Repeat: the child runs until it has succeeded num_cycles times; a failure stops it."""

from __future__ import annotations

from typing import Any

import pytest

import aiobt
from aiobt import Blackboard, NodeStatus
from aiobt.nodes.leaf import ConditionNode

from ._helpers import (
    FAILURE,
    IDLE,
    RUNNING,
    SKIPPED,
    SUCCESS,
    Leaves,
    Recorder,
    Step,
    statuses,
    wrap,
)


def _tree(factory: aiobt.BehaviorTreeFactory, cycles: str, child: str = '<C name="c"/>') -> Any:
    return factory.create_tree_from_text(wrap(f'<Repeat num_cycles="{cycles}">{child}</Repeat>'))


@pytest.mark.parametrize(
    ("step", "expected", "ticks"),
    [
        # A synchronous success with cycles left yields: RUNNING, and a wake-up.
        ("e", [RUNNING, RUNNING, SUCCESS], 3),
        # tick_once consumes the wake-ups: the three cycles in one call (spec §9.5 #61).
        ("o", [SUCCESS], 3),
    ],
)
async def test_repeat_sync_child_yields_between_cycles(
    step: Step, expected: list[NodeStatus], ticks: int
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = _tree(factory, "3")
    async with tree:
        assert await statuses(tree, len(expected), step) == expected
    assert leaves["c"].counters() == {"ticks": ticks}


async def test_repeat_next_cycle_after_running_child_starts_in_the_same_tick() -> None:
    """Async child (2 RUNNING ticks), num_cycles=2: RUNNING x4, then SUCCESS (spec §5.12);
    the cycle after a child that had been RUNNING starts in the same tick, no yield."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, RUNNING, SUCCESS, RUNNING, RUNNING, SUCCESS)
    tree = _tree(factory, "2", '<A name="a"/>')
    async with tree:
        assert await statuses(tree, 5) == [RUNNING, RUNNING, RUNNING, RUNNING, SUCCESS]
    assert leaves["a"].counters() == {"starts": 2, "runs": 4, "halts": 0}


@pytest.mark.parametrize("cycles", ["0", "-2", "-100"])
async def test_repeat_zero_or_below_minus_one_succeeds_without_ticking(cycles: str) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = _tree(factory, cycles)
    recorder = Recorder(tree)
    async with tree:
        assert await statuses(tree, 2) == [SUCCESS, SUCCESS]
    assert leaves.counters() == {}
    assert recorder.take()[:2] == ["Repeat IDLE->RUNNING", "Repeat RUNNING->SUCCESS"]


async def test_repeat_minus_one_repeats_forever() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = _tree(factory, "-1")
    async with tree:
        assert await statuses(tree, 50) == [RUNNING] * 50
    assert leaves["c"].counters() == {"ticks": 50}


@pytest.mark.parametrize(
    ("child", "expected"),
    [
        ([FAILURE], [FAILURE, FAILURE]),
        # success, then failure: the count goes back to 0, the next run repeats 3 times.
        ([SUCCESS, FAILURE, SUCCESS], [RUNNING, FAILURE, RUNNING, RUNNING, SUCCESS]),
    ],
)
async def test_repeat_failure_stops_and_resets_the_count(
    child: list[NodeStatus], expected: list[NodeStatus]
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", *child)
    tree = _tree(factory, "3")
    async with tree:
        assert await statuses(tree, len(expected)) == expected


async def test_repeat_reads_num_cycles_from_the_blackboard_every_tick() -> None:
    bb = Blackboard.create()
    bb.set("n", 2)
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap('<Repeat num_cycles="{n}"><C name="c"/></Repeat>'), bb
    )
    async with tree:
        assert await tree.tick_once() is SUCCESS
        assert leaves["c"].counters() == {"ticks": 2}
        assert await tree.tick_exactly_once() is RUNNING
        bb.set("n", 1)  # read again on the next tick: one cycle is done, enough now
        assert await tree.tick_exactly_once() is SUCCESS
    assert leaves["c"].counters() == {"ticks": 3}  # the last tick did not tick the child


@pytest.mark.parametrize(
    ("xml", "initial"),
    [
        ('<Repeat num_cycles="{n}"><C name="c"/></Repeat>', None),
        ('<Repeat num_cycles="{n}"><C name="c"/></Repeat>', "abc"),
    ],
    ids=["missing-entry", "not-an-integer"],
)
async def test_repeat_missing_num_cycles_is_a_tick_error(xml: str, initial: object) -> None:
    bb = Blackboard.create()
    if initial is not None:
        bb.set("n", initial)
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", SUCCESS)
    tree = factory.create_tree_from_text(wrap(xml), bb)
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == "Missing parameter [num_cycles] in RepeatNode"
    assert info.value.registration_id == "Repeat"


def test_repeat_literal_that_is_not_an_integer_fails_the_load() -> None:
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", SUCCESS)
    with pytest.raises(aiobt.LogicError, match='"num_cycles" and value "abc" can not be'):
        factory.create_tree_from_text(wrap('<Repeat num_cycles="abc"><C name="c"/></Repeat>'))


async def test_repeat_skipped_child_is_reset_and_repeat_skips() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap('<Repeat num_cycles="3"><C name="c" _skipIf="true"/></Repeat>')
    )
    async with tree:
        assert await statuses(tree, 2) == [SKIPPED, SKIPPED]
        assert tree.root_node.status is IDLE
    assert leaves.counters() == {}


async def test_repeat_skipped_child_ends_the_run_at_the_root() -> None:
    """Differs from BT.CPP (which keeps the count): cycle, skip, then three new cycles."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    bb = Blackboard.create()
    bb.set("s", False)
    tree = factory.create_tree_from_text(
        wrap('<Repeat num_cycles="3"><C name="c" _skipIf="s"/></Repeat>'), bb
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING  # count 1
        bb.set("s", True)
        assert await tree.tick_exactly_once() is SKIPPED  # the run ends: count 0
        bb.set("s", False)
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
    assert leaves["c"].counters() == {"ticks": 4}


async def test_repeat_skipped_in_a_sequence_next_run_counts_from_zero() -> None:
    """Here BT.CPP agrees: its Sequence halts the (still RUNNING) Repeat when it completes."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    bb = Blackboard.create()
    bb.set("s", False)
    tree = factory.create_tree_from_text(
        wrap(
            '<Sequence><Repeat num_cycles="2"><C name="c" _skipIf="s"/></Repeat>'
            "<AlwaysSuccess/></Sequence>"
        ),
        bb,
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING  # count 1
        bb.set("s", True)
        assert await tree.tick_exactly_once() is SUCCESS  # skipped; the Sequence completes
        bb.set("s", False)
        assert await tree.tick_exactly_once() is RUNNING  # a new run: count 1, not 2
        assert await tree.tick_exactly_once() is SUCCESS
    assert leaves["c"].counters() == {"ticks": 3}


async def test_repeat_halt_resets_the_count() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", SUCCESS, RUNNING, SUCCESS)
    tree = _tree(factory, "2", '<A name="a"/>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING  # count 1 (sync success, yields)
        assert await tree.tick_exactly_once() is RUNNING  # cycle 2 running
        await tree.halt_tree()
        assert leaves["a"].counters() == {"starts": 2, "runs": 0, "halts": 1}
        # Without the reset, this success would be the second cycle and end the run.
        assert await tree.tick_exactly_once() is RUNNING
        assert await tree.tick_exactly_once() is SUCCESS
    assert leaves["a"].counters() == {"starts": 4, "runs": 0, "halts": 1}


class _ReturnsIdle(ConditionNode):
    def tick(self) -> NodeStatus:
        return IDLE


async def test_repeat_child_returning_idle_is_an_error() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Idle", _ReturnsIdle)
    tree = factory.create_tree_from_text(wrap('<Repeat name="r" num_cycles="2"><Idle/></Repeat>'))
    async with tree:
        with pytest.raises(
            aiobt.NodeExecutionError,
            match=r"\[r\]: A children should not return IDLE|not allowed to set manually",
        ):
            await tree.tick_exactly_once()
