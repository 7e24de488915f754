"""``tree.changes()``: the status changes of a tree as an async stream (for SSE, websockets)."""

from __future__ import annotations

__all__ = ("ChangeStream", "StatusChange")

from collections import deque
from types import TracebackType
from typing import TYPE_CHECKING, NamedTuple

import anyio

from ..status import NodeStatus
from ._recorder import recorder_of

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree


class StatusChange(NamedTuple):
    """One status change of one node."""

    #: Seconds, from the event loop's clock anchored to the wall clock (virtual under
    #: ``aiobt.testing``'s virtual time): the time its tick started (see
    #: ``StatusChangeLogger``).
    timestamp: float
    node: TreeNode
    previous: NodeStatus
    status: NodeStatus

    @property
    def path(self) -> str:
        return self.node.full_path


class ChangeStream:
    """The status changes of a tree, in order, from its creation on.

    Bounded: at most ``max_buffer`` changes wait to be read. When a reader falls further
    behind, the **oldest** waiting changes are dropped and counted in ``dropped`` (a live view
    wants the latest state; a reader that needs every change reads fast enough or raises
    ``max_buffer``). The tick never waits for a reader.

    Use it as ``async with tree.changes() as changes: async for change in changes: ...``;
    leaving the block (or ``close()``) unsubscribes and ends the iteration.
    """

    def __init__(self, tree: Tree, max_buffer: int = 10_000) -> None:
        if max_buffer < 1:
            raise ValueError(f"max_buffer must be at least 1 (got {max_buffer!r})")
        self.max_buffer = max_buffer
        #: Changes dropped because the reader was more than ``max_buffer`` behind.
        self.dropped = 0
        self._buffer: deque[StatusChange] = deque()
        self._recorder = recorder_of(tree)
        self._recorder.add_callback(self._on_change)
        self._ready: anyio.Event | None = None
        self._closed = False

    def _on_change(
        self, timestamp: float, node: TreeNode, previous: NodeStatus, status: NodeStatus
    ) -> None:
        buffer = self._buffer
        buffer.append(StatusChange(timestamp, node, previous, status))
        if len(buffer) > self.max_buffer:
            buffer.popleft()
            self.dropped += 1
        ready = self._ready
        if ready is not None:
            self._ready = None
            ready.set()

    def __aiter__(self) -> ChangeStream:
        return self

    async def __anext__(self) -> StatusChange:
        while not self._buffer:
            if self._closed:
                raise StopAsyncIteration
            ready = self._ready = anyio.Event()
            await ready.wait()
        return self._buffer.popleft()

    def receive_nowait(self) -> StatusChange | None:
        """The next waiting change, or None."""
        return self._buffer.popleft() if self._buffer else None

    def close(self) -> None:
        """Unsubscribe; a reader waiting gets the changes still buffered, then the end."""
        if not self._closed:
            self._closed = True
            self._recorder.remove_callback(self._on_change)
            ready = self._ready
            if ready is not None:
                self._ready = None
                ready.set()

    async def aclose(self) -> None:
        self.close()

    async def __aenter__(self) -> ChangeStream:
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
