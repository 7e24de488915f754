"""The progress line of ``aiobt run``: elapsed time, the actions RUNNING, how many finished.

Status changes only update counters (they arrive in the tick, synchronously); a task draws
the line a few times a second on a terminal (rewritten in place), and, elsewhere (a log, a
pipe), a new line when the RUNNING actions changed, at most once a second.
"""

from __future__ import annotations

__all__ = ("Progress",)

from typing import TYPE_CHECKING, Final, TextIO

import anyio

from ..observers import StatusChangeLogger
from ..status import NodeStatus, NodeType

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

_TERMINAL_PERIOD: Final = 0.1
_LOG_PERIOD: Final = 1.0
_SHOWN: Final = 3  # RUNNING actions named on the line
_LEAVES: Final = (NodeType.ACTION, NodeType.CONDITION)


class Progress(StatusChangeLogger):
    """Counts the tree's leaves as they run; ``draw`` keeps the line up to date."""

    def __init__(self, tree: Tree, stream: TextIO) -> None:
        super().__init__(tree)
        self.transition_to_idle = True
        self._stream = stream
        self._terminal = stream.isatty()
        self._running: dict[int, str] = {}  # insertion order = when each started
        self.finished = 0
        self.failed = 0
        self._version = 0
        self._shown_version = -1
        self._width = 0

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        if node.node_type not in _LEAVES:
            return
        if status is NodeStatus.RUNNING:
            self._running[id(node)] = node.full_path
        else:
            self._running.pop(id(node), None)
            if status is NodeStatus.SUCCESS or status is NodeStatus.FAILURE:
                self.finished += 1
                self.failed += status is NodeStatus.FAILURE
        self._version += 1

    def line(self, elapsed: float) -> str:
        running = list(self._running.values())
        shown = ", ".join(running[:_SHOWN]) + (
            f" +{len(running) - _SHOWN}" if len(running) > _SHOWN else ""
        )
        what = f"running: {shown}" if running else "nothing running"
        return f"[{elapsed:6.1f} s] {what} | {self.finished} finished, {self.failed} failed"

    def _write(self, elapsed: float) -> None:
        text = self.line(elapsed)
        if self._terminal:
            self._stream.write("\r" + text.ljust(self._width))
            self._width = len(text)
        else:
            self._stream.write(text + "\n")
        self._stream.flush()

    async def draw(self) -> None:
        """Keep the line up to date until cancelled."""
        start = anyio.current_time()
        last = -_LOG_PERIOD
        while True:
            now = anyio.current_time() - start
            if self._terminal:
                self._write(now)
                await anyio.sleep(_TERMINAL_PERIOD)
                continue
            if self._version != self._shown_version and now - last >= _LOG_PERIOD:
                self._shown_version = self._version
                last = now
                self._write(now)
            await anyio.sleep(_TERMINAL_PERIOD)

    def finish(self) -> None:
        """End the line (a terminal's cursor goes to the next line)."""
        if self._terminal and self._width:
            self._stream.write("\r" + " " * self._width + "\r")
            self._stream.flush()
