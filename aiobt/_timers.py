"""The timer heap of one tree: Sleep, Delay and Timeout deadlines, with no threads.

A passive data structure: it knows nothing of tasks or of the tree. The tree's context runs
one task that sleeps until ``next_deadline()`` and fires what ``pop_due()`` returns, so
10,000 armed timers cost 10,000 heap entries and one sleeping task.
"""

from __future__ import annotations

__all__ = ("TimerHandle", "TimerHeap")

import bisect
import heapq
import itertools
import math
from collections.abc import Callable
from typing import Final

#: A heap with more cancelled entries than this, and more cancelled than live ones, is
#: rebuilt without them: a long Timeout around fast children, run 50,000 times, must not
#: leave 50,000 dead entries behind until their far deadline.
_COMPACT_AT: Final = 64
#: ``pop_due()`` pops this many due timers one by one; when more are due at once (10,000
#: Sleeps ending together), it takes the rest by sorting the heap: popping 10,000 entries
#: one by one costs ten times as much.
_POPS_BEFORE_SORTING: Final = 32


class TimerHandle:
    """A scheduled callback; ``cancel()`` makes sure it never runs."""

    __slots__ = ("_heap", "callback", "deadline")

    def __init__(self, heap: TimerHeap, deadline: float, callback: Callable[[], None]) -> None:
        self._heap: TimerHeap | None = heap
        self.deadline = deadline
        self.callback: Callable[[], None] | None = callback

    @property
    def cancelled(self) -> bool:
        return self.callback is None

    def cancel(self) -> None:
        if self.callback is not None:
            self.callback = None
            heap = self._heap
            if heap is not None:
                self._heap = None
                heap._cancelled_one()


class TimerHeap:
    """Deadlines in order. Entries are ``(deadline, sequence, handle)`` tuples: they compare
    in C, and the sequence keeps FIFO order among equal deadlines."""

    def __init__(self) -> None:
        self._entries: list[tuple[float, int, TimerHandle]] = []
        self._counter = itertools.count()
        #: Entries whose handle was cancelled but that are still in ``_entries``.
        self._cancelled = 0

    def __len__(self) -> int:
        """Live (not cancelled) timers."""
        return len(self._entries) - self._cancelled

    @property
    def entries(self) -> int:
        """Heap entries, cancelled ones included (what the heap holds in memory)."""
        return len(self._entries)

    def push(self, deadline: float, callback: Callable[[], None]) -> tuple[TimerHandle, bool]:
        """Add a timer; also return whether it is now the earliest one."""
        handle = TimerHandle(self, deadline, callback)
        entries = self._entries
        earliest = not entries or deadline < entries[0][0]
        heapq.heappush(entries, (deadline, next(self._counter), handle))
        return handle, earliest

    def next_deadline(self) -> float | None:
        """The earliest live deadline, dropping cancelled entries on top."""
        entries = self._entries
        while entries and entries[0][2].callback is None:
            heapq.heappop(entries)
            self._cancelled -= 1
        return entries[0][0] if entries else None

    def pop_due(self, now: float) -> list[Callable[[], None]]:
        """Remove and return the callbacks of every live timer due at ``now``, in order."""
        entries = self._entries
        taken: list[tuple[float, int, TimerHandle]] = []
        while entries and entries[0][0] <= now:
            if len(taken) == _POPS_BEFORE_SORTING:
                taken += self._sorted_due(now)
                break
            taken.append(heapq.heappop(entries))
        due: list[Callable[[], None]] = []
        for _, _, handle in taken:
            callback = handle.callback
            if callback is None:
                self._cancelled -= 1
            else:
                handle.callback = None
                handle._heap = None
                due.append(callback)
        return due

    def _sorted_due(self, now: float) -> list[tuple[float, int, TimerHandle]]:
        """Sort the heap (a sorted list is a heap too) and cut off the entries due at
        ``now``. When timers were armed in deadline order, the usual case, the list is
        sorted already and timsort only checks that, in linear time."""
        entries = self._entries
        entries.sort()
        # (now, inf) sorts after every entry due at now: (deadline, sequence, handle)
        # tuples never get to compare their handles with it.
        end = bisect.bisect_right(entries, (now, math.inf))
        due = entries[:end]
        del entries[:end]
        return due

    def clear(self) -> None:
        """Drop every timer: their callbacks never run (a node holding a handle holds
        nothing through it: the callback is a bound method of that node)."""
        for entry in self._entries:
            handle = entry[2]
            handle._heap = None
            handle.callback = None
        self._entries.clear()
        self._cancelled = 0

    def _cancelled_one(self) -> None:
        self._cancelled += 1
        cancelled = self._cancelled
        if cancelled > _COMPACT_AT and cancelled * 2 > len(self._entries):
            self._entries = [entry for entry in self._entries if entry[2].callback is not None]
            heapq.heapify(self._entries)
            self._cancelled = 0
