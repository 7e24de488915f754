"""Inverter: SUCCESS and FAILURE swapped, RUNNING and SKIPPED passed through."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.nodes.leaf import ConditionNode

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap


@pytest.mark.parametrize(
    ("child", "expected"),
    [
        ([SUCCESS], [FAILURE, FAILURE]),
        ([FAILURE], [SUCCESS, SUCCESS]),
        ([FAILURE, SUCCESS], [SUCCESS, FAILURE]),
    ],
)
async def test_inverter_swaps_completed_results(
    child: list[NodeStatus], expected: list[NodeStatus]
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", *child)
    tree = factory.create_tree_from_text(wrap('<Inverter><C name="c"/></Inverter>'))
    async with tree:
        assert await statuses(tree, len(expected)) == expected
    assert leaves["c"].counters() == {"ticks": len(expected)}


async def test_inverter_passes_running_through_then_inverts() -> None:
    """child RUNNING, RUNNING, SUCCESS -> RUNNING, RUNNING, FAILURE (spec §9.5 #65)."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, RUNNING, SUCCESS)
    tree = factory.create_tree_from_text(wrap('<Inverter><A name="a"/></Inverter>'))
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, FAILURE]
        assert tree.root_node.status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 2, "halts": 0}


async def test_inverter_passes_skipped_through() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(wrap('<Inverter><C name="c" _skipIf="true"/></Inverter>'))
    async with tree:
        assert await statuses(tree, 2) == [SKIPPED, SKIPPED]
        assert tree.root_node.status is IDLE
    assert leaves.counters() == {}


async def test_inverter_resets_the_child_before_its_own_status_changes() -> None:
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", SUCCESS)
    tree = factory.create_tree_from_text(wrap('<Inverter><C name="c"/></Inverter>'))
    recorder = Recorder(tree)
    async with tree:
        assert await tree.tick_exactly_once() is FAILURE
    assert recorder.take() == [
        "Inverter IDLE->RUNNING",
        "c IDLE->SUCCESS",
        "c SUCCESS->IDLE",
        "Inverter RUNNING->FAILURE",
        "Inverter FAILURE->IDLE",
    ]


async def test_inverter_halt_halts_the_running_child() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING)
    tree = factory.create_tree_from_text(wrap('<Inverter><A name="a"/></Inverter>'))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert tree.root_node.status is IDLE
        assert leaves["a"].status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}


class _ReturnsIdle(ConditionNode):
    def tick(self) -> NodeStatus:
        return IDLE


async def test_inverter_child_returning_idle_is_an_error() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Idle", _ReturnsIdle)
    tree = factory.create_tree_from_text(wrap('<Inverter name="inv"><Idle/></Inverter>'))
    async with tree:
        with pytest.raises(
            aiobt.NodeExecutionError,
            match=r"\[inv\]: A children should not return IDLE|not allowed to set manually",
        ):
            await tree.tick_exactly_once()
