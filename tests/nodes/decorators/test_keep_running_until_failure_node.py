"""KeepRunningUntilFailure: RUNNING after each success, FAILURE on the first failure."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus

from ._helpers import FAILURE, IDLE, RUNNING, SUCCESS, Leaves, Recorder, statuses, wrap


@pytest.mark.parametrize(
    ("child", "expected", "ticks"),
    [
        ([SUCCESS], [RUNNING, RUNNING, RUNNING], 3),
        ([FAILURE], [FAILURE, FAILURE], 2),
        ([SUCCESS, SUCCESS, FAILURE], [RUNNING, RUNNING, FAILURE], 3),
    ],
)
async def test_keep_running_until_failure_table(
    child: list[NodeStatus], expected: list[NodeStatus], ticks: int
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", *child)
    tree = factory.create_tree_from_text(
        wrap('<KeepRunningUntilFailure><C name="c"/></KeepRunningUntilFailure>')
    )
    async with tree:
        assert await statuses(tree, len(expected)) == expected
    assert leaves["c"].counters() == {"ticks": ticks}


async def test_keep_running_until_failure_success_does_not_wake_the_tree() -> None:
    """One child tick per tick_once: a success yields RUNNING without a wake-up."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap('<KeepRunningUntilFailure><C name="c"/></KeepRunningUntilFailure>')
    )
    async with tree:
        assert await statuses(tree, 3, "o") == [RUNNING, RUNNING, RUNNING]
    assert leaves["c"].counters() == {"ticks": 3}


async def test_keep_running_until_failure_running_child_is_running() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, FAILURE)
    tree = factory.create_tree_from_text(
        wrap('<KeepRunningUntilFailure><A name="a"/></KeepRunningUntilFailure>')
    )
    async with tree:
        assert await statuses(tree, 2) == [RUNNING, FAILURE]
    assert leaves["a"].counters() == {"starts": 1, "runs": 1, "halts": 0}


async def test_keep_running_until_failure_skipped_child_is_running() -> None:
    """A skipped child gives RUNNING, not SKIPPED (spec §1.6)."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = factory.create_tree_from_text(
        wrap('<KeepRunningUntilFailure><C name="c" _skipIf="true"/></KeepRunningUntilFailure>')
    )
    async with tree:
        assert await statuses(tree, 2) == [RUNNING, RUNNING]
    assert leaves.counters() == {}


async def test_keep_running_until_failure_resets_the_child_after_each_success() -> None:
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap('<KeepRunningUntilFailure name="k"><C name="c"/></KeepRunningUntilFailure>')
    )
    recorder = Recorder(tree)
    async with tree:
        await statuses(tree, 2)
    assert recorder.take() == [
        "k IDLE->RUNNING",
        "c IDLE->SUCCESS",
        "c SUCCESS->IDLE",
        "c IDLE->SUCCESS",
        "c SUCCESS->IDLE",
        "k RUNNING->IDLE",  # leaving the scope halts the tree
    ]


async def test_keep_running_until_failure_halt_restarts_the_child() -> None:
    """The conformance case halt_keep_running_decorator: halt, then the child starts anew."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING)
    tree = factory.create_tree_from_text(
        wrap('<KeepRunningUntilFailure><A name="a"/></KeepRunningUntilFailure>')
    )
    async with tree:
        assert await tree.tick_once() is RUNNING
        await tree.halt_tree()
        assert tree.root_node.status is IDLE
        assert await tree.tick_once() is RUNNING
    assert leaves["a"].counters() == {"starts": 2, "runs": 0, "halts": 2}
