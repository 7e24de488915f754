"""Sequence and Fallback fuse the tick envelope and their loop into one frame
(``SequentialNode.execute_tick``): what the generic envelope did must still happen, for
subclasses with their own ``tick()``, for an observer attached in the middle of a tick, and
with pre/post-conditions on the control itself."""

from __future__ import annotations

from typing import ClassVar

import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.nodes.controls.sequence_node import SequenceNode
from aiobt.testing import TransitionRecorder, wrap_main

pytestmark = pytest.mark.anyio

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class CountingSequence(SequenceNode):
    """A subclass with its own tick(): the generic envelope calls it."""

    ticks = 0

    def tick(self) -> NodeStatus:
        CountingSequence.ticks += 1
        return super().tick()


async def test_a_subclass_with_its_own_tick_is_ticked_through_it() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("CountingSequence", CountingSequence)
    tree = factory.create_tree_from_text(
        wrap_main("<CountingSequence><AlwaysSuccess/><AlwaysSuccess/></CountingSequence>")
    )
    CountingSequence.ticks = 0
    recorder = TransitionRecorder(tree)
    async with tree:
        assert await tree.tick_once() is SUCCESS
        assert await tree.tick_once() is SUCCESS
    assert CountingSequence.ticks == 2
    assert recorder.ticks[0] == [
        "CountingSequence IDLE->RUNNING",
        "AlwaysSuccess IDLE->SUCCESS",
        "AlwaysSuccess IDLE->SUCCESS",
        "AlwaysSuccess SUCCESS->IDLE",
        "AlwaysSuccess SUCCESS->IDLE",
        "CountingSequence RUNNING->SUCCESS",
        "CountingSequence SUCCESS->IDLE",
    ]


class Subscribe(aiobt.SyncActionNode):
    """Attaches a recorder to its own tree in the middle of the tick."""

    recorders: ClassVar[list[TransitionRecorder]] = []
    tree: ClassVar[aiobt.Tree | None] = None

    def tick(self) -> NodeStatus:
        if not Subscribe.recorders:
            assert Subscribe.tree is not None
            Subscribe.recorders.append(TransitionRecorder(Subscribe.tree))
        return SUCCESS


async def test_an_observer_attached_during_a_tick_sees_the_rest_of_it() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Subscribe", Subscribe)
    tree = factory.create_tree_from_text(
        wrap_main("<Fallback><Sequence><Subscribe/><AlwaysFailure/></Sequence></Fallback>")
    )
    Subscribe.tree, Subscribe.recorders = tree, []
    async with tree:
        assert await tree.tick_once() is FAILURE
    # Subscribe's IDLE -> SUCCESS is stored after its tick() subscribed: every change from
    # the subscription on is seen, those of the parents ticking it too.
    assert Subscribe.recorders[0].lines == [
        "Subscribe IDLE->SUCCESS",
        "AlwaysFailure IDLE->FAILURE",
        "Subscribe SUCCESS->IDLE",
        "AlwaysFailure FAILURE->IDLE",
        "Sequence RUNNING->FAILURE",
        "Sequence FAILURE->IDLE",
        "Fallback RUNNING->FAILURE",
        "Fallback FAILURE->IDLE",
    ]


@pytest.mark.parametrize(
    ("attributes", "expected"),
    [
        ('_skipIf="true"', NodeStatus.SKIPPED),
        ('_successIf="true"', SUCCESS),
        ('_post="n := 7"', FAILURE),
    ],
)
async def test_conditions_on_the_control_take_the_generic_envelope(
    attributes: str, expected: NodeStatus
) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main(f"<Sequence {attributes}><AlwaysSuccess/><AlwaysFailure/></Sequence>")
    )
    tree.root_blackboard().set("n", 0)
    async with tree:
        assert await tree.tick_once() is expected
    assert tree.root_blackboard().get("n") == (7 if "_post" in attributes else 0)
    assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())


async def test_a_leaf_returning_idle_fails_as_the_sequence_ticking_it() -> None:
    """As before the fusion: the leaf's LogicError leaves through the Sequence's envelope."""

    class ReturnsIdle(aiobt.SyncActionNode):
        def tick(self) -> NodeStatus:
            return NodeStatus.IDLE

    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("ReturnsIdle", ReturnsIdle)
    tree = factory.create_tree_from_text(wrap_main("<Sequence><ReturnsIdle/></Sequence>"))
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_once()
    assert str(info.value) == (
        "Exception in node 'Sequence::1' [Sequence]: Node [ReturnsIdle]: you are not allowed "
        "to set manually the status to IDLE. If you know what you are doing (?) use "
        "reset_status() instead."
    )
