"""StatusChangeLogger: every status change of every node of a tree, in order
(BT.CPP include/behaviortree_cpp/loggers/abstract_logger.h)."""

from __future__ import annotations

__all__ = ("StatusChangeLogger",)

from types import TracebackType
from typing import TYPE_CHECKING

from ..status import NodeStatus
from ._recorder import recorder_of

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

IDLE = NodeStatus.IDLE
SKIPPED = NodeStatus.SKIPPED


class StatusChangeLogger:
    """Subscribe to every node of ``tree``; override ``callback``.

    ``callback(timestamp, node, prev_status, status)`` is called synchronously on each actual
    change, including changes back to IDLE (``transition_to_idle``, True by default).
    ``timestamp`` is in seconds, from the event loop's clock anchored to the wall clock
    (virtual under ``aiobt.testing``): the time the tick started for every change of a tick,
    the change's own time for a change outside ticks (a halt from ``halt_tree()``). Every
    observer of the tree sees the same timestamp for a change.
    A node that returns SKIPPED is notified as ``IDLE -> SKIPPED -> IDLE``; this logger shows
    those two changes only with ``show_skipped = True`` (False by default: BT.CPP's loggers
    never see SKIPPED, and the conformance traces are BT.CPP's). ``enabled = False`` pauses
    it; ``close()`` (or leaving ``with logger:``) unsubscribes.

    The loggers of ``aiobt.loggers`` and ``TreeObserver`` are ``BatchLogger`` s instead: they
    show SKIPPED, and take the changes in batches, which costs the tick much less (a callback
    per change costs about what the tick of that node costs).
    """

    def __init__(self, tree: Tree) -> None:
        self.enabled = True
        self.transition_to_idle = True
        self.show_skipped = False
        self._recorder = recorder_of(tree)
        self._recorder.add_callback(self._on_change)
        self._closed = False

    def _on_change(
        self, timestamp: float, node: TreeNode, prev: NodeStatus, status: NodeStatus
    ) -> None:
        if not self.enabled:
            return
        if (status is SKIPPED or prev is SKIPPED) and not self.show_skipped:
            return
        if status is IDLE and not self.transition_to_idle:
            return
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
            self._recorder.remove_callback(self._on_change)

    def __enter__(self) -> StatusChangeLogger:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
