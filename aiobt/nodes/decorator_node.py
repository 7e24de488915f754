"""DecoratorNode: the base of nodes with exactly one child (BT.CPP src/decorator_node.cpp)."""

from __future__ import annotations

__all__ = ("DecoratorNode",)

import weakref
from collections.abc import Iterator
from typing import ClassVar

from ..errors import LogicError
from ..status import NodeStatus, NodeType
from .tree_node import NodeConfig, TreeNode

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED
IDLE = NodeStatus.IDLE


class DecoratorNode(TreeNode):
    """A node with one child. A completed child is reset after every tick; ``halt()`` halts
    the child if it is RUNNING and resets it.

    Differs from BT.CPP: a decorator that returns SKIPPED ends IDLE.
    """

    node_type: ClassVar[NodeType] = NodeType.DECORATOR
    _idle_when_skipped: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._child: TreeNode | None = None

    @property
    def child(self) -> TreeNode:
        child = self._child
        if child is None:
            raise LogicError(f"the decorator '{self.full_path}' has no child")
        return child

    def set_child(self, child: TreeNode) -> None:
        if self._child is not None:
            raise LogicError(f"the decorator '{self.full_path}' already has a child")
        child._parent = weakref.ref(self)  # weak: see TreeNode._parent
        self._child = child

    def iter_children(self) -> Iterator[TreeNode]:
        return iter(() if self._child is None else (self._child,))

    def execute_tick(self) -> NodeStatus:
        result = TreeNode.execute_tick(self)
        child = self._child
        if child is not None:
            child_status = child.status
            if child_status is SUCCESS or child_status is FAILURE:
                child.reset_status()
        return result

    def halt(self) -> None:
        self.reset_child()
        self.reset_status()

    def reset_child(self) -> None:
        """Halt the child if RUNNING (running its ``_onHalted``), then reset it."""
        child = self._child
        if child is None:
            return
        if child.status is RUNNING:
            child.halt_node()
        child.reset_status()
