"""AlwaysFailure: FAILURE on every tick, no ports, no state."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus, StatusChangeLogger
from aiobt.nodes.actions import AlwaysFailureNode
from aiobt.nodes.tree_node import TreeNode

FAILURE = NodeStatus.FAILURE


# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = pytest.mark.anyio


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


class Recorder(StatusChangeLogger):
    def __init__(self, tree: aiobt.Tree) -> None:
        super().__init__(tree)
        self.lines: list[str] = []

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        self.lines.append(f"{node.name} {prev_status.name}->{status.name}")


async def test_always_failure_returns_failure_on_every_tick() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap("<AlwaysFailure/>"))
    recorder = Recorder(tree)
    async with tree:
        statuses = [await tree.tick_exactly_once() for _ in range(3)]
    assert statuses == [FAILURE] * 3
    assert recorder.lines == ["AlwaysFailure IDLE->FAILURE", "AlwaysFailure FAILURE->IDLE"] * 3


async def test_always_failure_is_registered_with_no_ports() -> None:
    factory = aiobt.BehaviorTreeFactory()
    registration = factory.registration("AlwaysFailure")
    assert registration is not None
    assert registration.node_class is AlwaysFailureNode
    assert registration.manifest.ports == ()
    with pytest.raises(aiobt.PortError, match=r"a port with name \[foo\]"):
        factory.create_tree_from_text(wrap('<AlwaysFailure foo="1"/>'))


async def test_always_failure_halt_resets_to_idle() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap('<Fallback><AlwaysFailure name="a"/><Sleep msec="1000"/></Fallback>')
    )
    async with tree:
        assert await tree.tick_exactly_once() is NodeStatus.RUNNING
        await tree.halt_tree()
        assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())
        assert await tree.tick_exactly_once() is NodeStatus.RUNNING
