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

    __slots__ = ("callback", "deadline")

    def __init__(self, deadline: float, callback: Callable[[], None]) -> None:
        self.deadline = deadline
        self.callback: Callable[[], None] | None = callback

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
        #: (deadline, sequence, handle): tuples compare in C, the sequence keeps FIFO order.
        self._heap: list[tuple[float, int, TimerHandle]] = []
        self._counter = itertools.count()
        self._changed: anyio.Event | None = None
        self._serving = False

    def _now(self) -> float:
        # On asyncio, the loop's clock is what anyio.current_time() reads (virtual-time loops
        # included), without the backend lookup anyio does on every call.
        loop = self._context.loop
        return loop.time() if loop is not None else anyio.current_time()

    def call_later(self, delay: float, callback: Callable[[], None]) -> TimerHandle:
        """Run ``callback`` (sync, in the timer task) ``delay`` seconds from now."""
        deadline = self._now() + max(delay, 0.0)
        handle = TimerHandle(deadline, callback)
        heap = self._heap
        earliest = not heap or deadline < heap[0][0]
        heapq.heappush(heap, (deadline, next(self._counter), handle))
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
                while heap and heap[0][2].callback is None:
                    heapq.heappop(heap)
                changed = self._changed = anyio.Event()
                if not heap:
                    await changed.wait()
                    continue
                with anyio.move_on_at(heap[0][0]):
                    await changed.wait()
                now = self._now()
                fired = False
                while heap and heap[0][0] <= now:
                    callback = heapq.heappop(heap)[2].callback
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
