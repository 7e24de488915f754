"""RunOnce: the child runs until it completes once; then SKIPPED, or its result again."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap


@pytest.mark.parametrize(
    ("then_skip", "child", "expected"),
    [
        ("", [FAILURE], [FAILURE, SKIPPED, SKIPPED]),
        ('then_skip="true"', [SUCCESS], [SUCCESS, SKIPPED, SKIPPED]),
        ('then_skip="false"', [FAILURE, SUCCESS], [FAILURE, FAILURE, FAILURE]),
        ('then_skip="false"', [SUCCESS, FAILURE], [SUCCESS, SUCCESS, SUCCESS]),
    ],
)
async def test_run_once_ticks_the_child_once(
    then_skip: str, child: list[NodeStatus], expected: list[NodeStatus]
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", *child)
    tree = factory.create_tree_from_text(wrap(f'<RunOnce {then_skip}><C name="c"/></RunOnce>'))
    async with tree:
        assert await statuses(tree, len(expected)) == expected
    assert leaves["c"].counters() == {"ticks": 1}


async def test_run_once_waits_for_a_running_child() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, SUCCESS)
    tree = factory.create_tree_from_text(wrap('<RunOnce><A name="a"/></RunOnce>'))
    async with tree:
        assert await statuses(tree, 4) == [RUNNING, SUCCESS, SKIPPED, SKIPPED]
    assert leaves["a"].counters() == {"starts": 1, "runs": 1, "halts": 0}


async def test_run_once_skipped_child_is_tried_again_later() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    bb = aiobt.Blackboard.create()
    bb.set("s", True)
    tree = factory.create_tree_from_text(wrap('<RunOnce><C name="c" _skipIf="s"/></RunOnce>'), bb)
    async with tree:
        assert await statuses(tree, 2) == [SKIPPED, SKIPPED]  # nothing remembered
        bb.set("s", False)
        assert await statuses(tree, 2) == [FAILURE, SKIPPED]
    assert leaves["c"].counters() == {"ticks": 1}


async def test_run_once_in_a_sequence_runs_its_child_on_the_first_run_only() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("A", SUCCESS)
    leaves.condition("B", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap('<Sequence><RunOnce><A name="a"/></RunOnce><B name="b"/></Sequence>')
    )
    async with tree:
        assert await statuses(tree, 3) == [SUCCESS, SUCCESS, SUCCESS]
    assert leaves.counters() == {"a": {"ticks": 1}, "b": {"ticks": 3}}


async def test_run_once_reports_its_status_without_running_when_then_skip_is_false() -> None:
    """Once done, the node goes IDLE -> FAILURE directly (no RUNNING in between)."""
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", FAILURE)
    tree = factory.create_tree_from_text(wrap('<RunOnce then_skip="false"><C name="c"/></RunOnce>'))
    recorder = Recorder(tree)
    async with tree:
        await statuses(tree, 2)
    assert recorder.take() == [
        "RunOnce IDLE->RUNNING",
        "c IDLE->FAILURE",
        "c FAILURE->IDLE",
        "RunOnce RUNNING->FAILURE",
        "RunOnce FAILURE->IDLE",
        "RunOnce IDLE->FAILURE",
        "RunOnce FAILURE->IDLE",
    ]


async def test_run_once_is_not_rearmed_by_halt_tree() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(wrap('<RunOnce><C name="c"/></RunOnce>'))
    async with tree:
        assert await tree.tick_once() is SUCCESS
        await tree.halt_tree()
        assert await tree.tick_once() is SKIPPED
    assert leaves["c"].counters() == {"ticks": 1}


async def test_run_once_halt_halts_the_running_child_and_it_restarts() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, RUNNING, SUCCESS)
    tree = factory.create_tree_from_text(wrap('<RunOnce><A name="a"/></RunOnce>'))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert leaves["a"].status is IDLE
        # Not completed yet: the child starts again.
        assert await statuses(tree, 3) == [RUNNING, SUCCESS, SKIPPED]
    assert leaves["a"].counters() == {"starts": 2, "runs": 1, "halts": 1}


async def test_run_once_then_skip_from_the_blackboard_is_read_every_tick() -> None:
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", FAILURE)
    bb = aiobt.Blackboard.create()
    bb.set("skip", False)
    tree = factory.create_tree_from_text(
        wrap('<RunOnce then_skip="{skip}"><C name="c"/></RunOnce>'), bb
    )
    async with tree:
        assert await statuses(tree, 2) == [FAILURE, FAILURE]
        bb.set("skip", True)
        assert await tree.tick_exactly_once() is SKIPPED
        bb.unset("skip")  # unreadable -> true
        assert await tree.tick_exactly_once() is SKIPPED
