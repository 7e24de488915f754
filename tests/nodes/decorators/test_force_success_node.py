"""ForceSuccess: a completed child becomes SUCCESS; RUNNING and SKIPPED pass through."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap


@pytest.mark.parametrize("child", [SUCCESS, FAILURE])
async def test_force_success_turns_a_completed_child_into_success(child: NodeStatus) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", child)
    tree = factory.create_tree_from_text(wrap('<ForceSuccess><C name="c"/></ForceSuccess>'))
    async with tree:
        assert await statuses(tree, 2) == [SUCCESS, SUCCESS]
    assert leaves["c"].counters() == {"ticks": 2}


@pytest.mark.parametrize("final", [SUCCESS, FAILURE])
async def test_force_success_passes_running_through(final: NodeStatus) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, RUNNING, final)
    tree = factory.create_tree_from_text(wrap('<ForceSuccess><A name="a"/></ForceSuccess>'))
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
    assert leaves["a"].counters() == {"starts": 1, "runs": 2, "halts": 0}


async def test_force_success_passes_skipped_through() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap('<ForceSuccess><C name="c" _skipIf="true"/></ForceSuccess>')
    )
    async with tree:
        assert await statuses(tree, 2) == [SKIPPED, SKIPPED]
        assert tree.root_node.status is IDLE
    assert leaves.counters() == {}


async def test_force_success_resets_the_child_before_its_own_status_changes() -> None:
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", FAILURE)
    tree = factory.create_tree_from_text(wrap('<ForceSuccess><C name="c"/></ForceSuccess>'))
    recorder = Recorder(tree)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
    assert recorder.take() == [
        "ForceSuccess IDLE->RUNNING",
        "c IDLE->FAILURE",
        "c FAILURE->IDLE",
        "ForceSuccess RUNNING->SUCCESS",
        "ForceSuccess SUCCESS->IDLE",
    ]


async def test_force_success_halt_halts_the_running_child() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING)
    tree = factory.create_tree_from_text(wrap('<ForceSuccess><A name="a"/></ForceSuccess>'))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert tree.root_node.status is IDLE
        assert leaves["a"].status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}
