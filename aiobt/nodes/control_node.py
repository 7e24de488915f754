"""ControlNode: the base of nodes with one or more children (BT.CPP src/control_node.cpp)."""

from __future__ import annotations

__all__ = ("ControlNode",)

import weakref
from collections.abc import Iterator
from typing import ClassVar

from ..status import NodeStatus, NodeType
from .tree_node import NodeConfig, TreeNode

RUNNING = NodeStatus.RUNNING
SKIPPED = NodeStatus.SKIPPED
IDLE = NodeStatus.IDLE


class ControlNode(TreeNode):
    """A node with children. ``halt()`` halts the RUNNING children and resets all of them.

    Differs from BT.CPP: a control node that returns SKIPPED ends IDLE (BT.CPP leaves it
    RUNNING), so its own pre-conditions are evaluated again on the next tick.
    """

    node_type: ClassVar[NodeType] = NodeType.CONTROL
    _idle_when_skipped: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self.children: list[TreeNode] = []

    def add_child(self, child: TreeNode) -> None:
        child._parent = weakref.ref(self)  # weak: see TreeNode._parent
        child._child_index = len(self.children)
        self.children.append(child)

    def iter_children(self) -> Iterator[TreeNode]:
        return iter(self.children)

    def halt(self) -> None:
        self.reset_children()
        self.reset_status()

    def reset_children(self) -> None:
        """Halt every RUNNING child (running its ``_onHalted``), then reset every child.

        One halt for all of them: their tasks' cleanups are awaited together."""
        self._hold_halts()
        try:
            for child in self.children:
                status = child.status
                if status is not IDLE:
                    if status is RUNNING:
                        child.halt_node()
                    child.reset_status()
        finally:
            self._release_halts()

    def halt_child(self, index: int) -> None:
        """Halt child ``index`` if RUNNING, then reset it."""
        child = self.children[index]
        if child.status is RUNNING:
            child.halt_node()
        child.reset_status()

    def halt_children(self, first: int) -> None:
        """``halt_child`` for every child from ``first`` on, as one halt."""
        self._hold_halts()
        try:
            for index in range(first, len(self.children)):
                self.halt_child(index)
        finally:
            self._release_halts()
