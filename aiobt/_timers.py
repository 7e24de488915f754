"""One timer heap per tree, served by a single task: Sleep, Delay and Timeout use no threads.

Each timer is a heap entry; one task sleeps until the earliest deadline, fires what is due
and goes back to sleep. 10,000 armed timers cost 10,000 heap entries and one sleeping task.
Deadlines use ``anyio.current_time()``, so trio's ``MockClock`` and virtual-time loops apply.
"""

from __future__ import annotations

__all__ = ("TimerHandle", "TimerQueue")

import heapq
import itertools
from collections.abc import Callable
from typing import TYPE_CHECKING

import anyio

if TYPE_CHECKING:
    from ._context import TreeContext


class TimerHandle:
    """A scheduled callback; ``cancel()`` makes sure it never runs."""

    __slots__ = ("callback", "deadline", "seq")

    def __init__(self, deadline: float, seq: int, callback: Callable[[], None]) -> None:
        self.deadline = deadline
        self.seq = seq
        self.callback: Callable[[], None] | None = callback

    def __lt__(self, other: TimerHandle) -> bool:
        return (self.deadline, self.seq) < (other.deadline, other.seq)

    @property
    def cancelled(self) -> bool:
        return self.callback is None

    def cancel(self) -> None:
        # Lazy deletion: the entry stays in the heap and is dropped when it reaches the top.
        self.callback = None


class TimerQueue:
    """The timers of one tree. Callbacks run in the timer task, never inside a tick."""

    def __init__(self, context: TreeContext) -> None:
        self._context = context
        self._heap: list[TimerHandle] = []
        self._counter = itertools.count()
        self._changed: anyio.Event | None = None
        self._serving = False

    def call_later(self, delay: float, callback: Callable[[], None]) -> TimerHandle:
        """Run ``callback`` (sync, in the timer task) ``delay`` seconds from now."""
        handle = TimerHandle(anyio.current_time() + max(delay, 0.0), next(self._counter), callback)
        earliest = not self._heap or handle < self._heap[0]
        heapq.heappush(self._heap, handle)
        if not self._serving:
            self._serving = True
            self._context.spawn(self._serve)
        elif earliest and self._changed is not None:
            self._changed.set()
        return handle

    def reset(self) -> None:
        """Forget every timer (the tree's scope closed and its timer task is gone)."""
        self._heap.clear()
        self._serving = False
        self._changed = None

    async def _serve(self) -> None:
        heap = self._heap
        try:
            while True:
                while heap and heap[0].callback is None:
                    heapq.heappop(heap)
                changed = self._changed = anyio.Event()
                if not heap:
                    await changed.wait()
                    continue
                with anyio.move_on_at(heap[0].deadline):
                    await changed.wait()
                now = anyio.current_time()
                fired = False
                while heap and heap[0].deadline <= now:
                    callback = heapq.heappop(heap).callback
                    if callback is not None:
                        fired = True
                        try:
                            callback()
                        except Exception as exc:  # the tree raises it at its next tick
                            self._context.fail(exc)
                if fired:
                    await self._context.after_timers()
        finally:
            self._serving = False
            self._changed = None
