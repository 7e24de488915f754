"""StdCoutLogger: one ``NAME  PREV -> NEW`` line per transition
(BT.CPP loggers/bt_cout_logger.cpp)."""

from __future__ import annotations

__all__ = ("StdCoutLogger",)

import sys
from typing import TYPE_CHECKING, TextIO

from ..status import NodeStatus
from .base import StatusChangeLogger

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree


class StdCoutLogger(StatusChangeLogger):
    """Print ``[timestamp]: NAME  PREV -> NEW`` for every transition.

    Args:
        tree: the tree to observe.
        stream: where to write (standard output by default).
        timestamps: prefix each line with seconds since the epoch, as BT.CPP does.
    """

    def __init__(
        self, tree: Tree, stream: TextIO | None = None, *, timestamps: bool = False
    ) -> None:
        super().__init__(tree)
        self._stream = stream
        self._timestamps = timestamps

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        stream = self._stream if self._stream is not None else sys.stdout
        prefix = f"[{timestamp:.3f}]: " if self._timestamps else ""
        stream.write(f"{prefix}{node.name:<25} {prev_status.name} -> {status.name}\n")

    def flush(self) -> None:
        (self._stream if self._stream is not None else sys.stdout).flush()
