"""Breakpoints the viewer sets on a live tree (only when created with ``breakpoints=True``).

A breakpoint is a pre-tick function on its node: before each tick of that node the tick
waits, without blocking the event loop, until the page says "continue". The wait is the one
aiobt's Groot2 publisher uses: the tick runs in the tree's runner (a greenlet), and
``runner.wait(event.wait())`` suspends it there while the loop keeps serving everything else,
the viewer included. Kept without any web dependency.
"""

from __future__ import annotations

__all__ = ("Breakpoints",)

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

import anyio
import anyio.from_thread
import anyio.lowlevel

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..status import NodeStatus
    from ..tree import Tree


@dataclass
class _Pause:
    """A tick waiting at a breakpoint: what releases it, from its own thread or another."""

    node: int
    released: anyio.Event
    token: anyio.lowlevel.EventLoopToken
    thread: int

    def release(self) -> None:
        if threading.get_ident() == self.thread:
            self.released.set()
        else:  # the viewer is served by another thread's loop than the tree's
            anyio.from_thread.run_sync(self.released.set, token=self.token)


class Breakpoints:
    """The breakpoints of one tree, by node index (``tree.iter_nodes()`` order).

    Args:
        tree: the tree; from now on its ticks run in its runner, so that they can pause.
    """

    def __init__(self, tree: Tree) -> None:
        self._nodes: list[TreeNode] = list(tree.iter_nodes())
        self._context = tree._context
        # Decided when a run starts: set now, so the next run can pause.
        self._context.uses_runner = True
        self._lock = threading.Lock()
        self._set: set[int] = set()
        self._pause: _Pause | None = None
        #: +1 on every change (set, cleared, paused, continued): what streams watch.
        self.version = 0

    def __len__(self) -> int:
        return len(self._nodes)

    def state(self) -> tuple[int, list[int], int | None]:
        """``(version, the nodes with a breakpoint, the node paused at or None)``."""
        with self._lock:
            pause = self._pause
            return self.version, sorted(self._set), pause.node if pause else None

    def set(self, index: int) -> None:
        """Pause before each tick of node ``index`` (IDLE or RUNNING) from now on."""
        with self._lock:
            if index in self._set:
                return
            self._set.add(index)
            self.version += 1

        def pre_tick(node: TreeNode) -> NodeStatus | None:
            self._paused_at(index)
            return None  # then the real tick runs

        self._nodes[index].set_pre_tick_function(pre_tick)

    def clear(self, index: int) -> None:
        """Remove the breakpoint of node ``index``; a tick paused there goes on."""
        with self._lock:
            if index not in self._set:
                return
            self._set.discard(index)
            self.version += 1
            pause = self._pause if self._pause and self._pause.node == index else None
            if pause is not None:
                self._end(pause)
        self._nodes[index].set_pre_tick_function(None)
        if pause is not None:
            pause.release()

    def resume(self) -> bool:
        """Let the paused tick go on; False when no tick is paused."""
        with self._lock:
            pause = self._pause
            if pause is not None:
                self._end(pause)
        if pause is None:
            return False
        pause.release()
        return True

    def _end(self, pause: _Pause) -> None:
        """With the lock held: ``pause`` is over from now on, for ``state()`` too, though the
        tick it releases only goes on at its next turn in the loop (a page would otherwise
        be told the tick is still paused, by a reply that may come after the stream's
        news that it is not)."""
        if self._pause is pause:
            self._pause = None
            self.version += 1

    def close(self) -> None:
        """Remove every breakpoint and let a paused tick go on (the viewer is closing)."""
        for index in self.state()[1]:
            self.clear(index)
        self.resume()

    def _paused_at(self, index: int) -> None:
        """In the tick, before node ``index``: wait until released."""
        runner = self._context.runner
        if not runner.in_worker():
            return  # a tick outside the runner (a run started before) cannot wait
        pause = _Pause(index, anyio.Event(), anyio.lowlevel.current_token(), threading.get_ident())
        with self._lock:
            if index not in self._set:
                return
            self._pause = pause
            self.version += 1
        try:
            runner.wait(pause.released.wait())
        finally:
            with self._lock:
                self._end(pause)
