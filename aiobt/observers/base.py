"""StatusChangeLogger: every status change of every node of a tree, in order
(BT.CPP include/behaviortree_cpp/loggers/abstract_logger.h)."""

from __future__ import annotations

__all__ = ("StatusChangeLogger",)

from types import TracebackType
from typing import TYPE_CHECKING

from ..status import NodeStatus

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree


class StatusChangeLogger:
    """Subscribe to every node of ``tree``; override ``callback``.

    ``callback(timestamp, node, prev_status, status)`` is called synchronously on each actual
    change, including changes back to IDLE (``transition_to_idle``, True by default). SKIPPED
    never appears: it is never stored. ``enabled = False`` pauses it; ``close()`` (or leaving
    ``with logger:``) unsubscribes.
    """

    def __init__(self, tree: Tree) -> None:
        self.enabled = True
        self.transition_to_idle = True
        self._observers = tree._context.observers
        self._observers.append(self._on_change)
        self._closed = False

    def _on_change(
        self, timestamp: float, node: TreeNode, prev: NodeStatus, status: NodeStatus
    ) -> None:
        if self.enabled and (self.transition_to_idle or status is not NodeStatus.IDLE):
            self.callback(timestamp, node, prev, status)

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        """Called for each status change. Override it."""

    def flush(self) -> None:
        """Write out anything buffered (nothing here)."""

    def close(self) -> None:
        """Stop observing the tree."""
        if not self._closed:
            self._closed = True
            self._observers.remove(self._on_change)

    def __enter__(self) -> StatusChangeLogger:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
