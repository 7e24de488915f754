"""The tree's timer heap (``aiobt/_timers.py``) on its own: due timers come out in deadline
order (FIFO among equal deadlines), cancelled ones never, whether few are due (popped one
by one) or many at once (taken by sorting the heap), and the heap stays usable after."""

from __future__ import annotations

import random
from collections.abc import Callable

import pytest

from aiobt._timers import _POPS_BEFORE_SORTING, TimerHandle, TimerHeap


def _arm(
    heap: TimerHeap, deadlines: list[float], fired: list[str] | None = None, first: int = 0
) -> tuple[list[str], list[TimerHandle]]:
    """A timer per deadline, in that order; each callback appends its index (counted from
    ``first``) to ``fired`` (a new list unless given)."""
    fired = [] if fired is None else fired
    handles = []

    def callback(index: int) -> Callable[[], None]:
        return lambda: fired.append(str(index))

    for index, deadline in enumerate(deadlines, first):
        handles.append(heap.push(deadline, callback(index))[0])
    return fired, handles


def _fire(callbacks: list[Callable[[], None]]) -> None:
    for callback in callbacks:
        callback()


def _expected(deadlines: list[float], now: float, cancelled: set[int]) -> list[str]:
    due = [(d, i) for i, d in enumerate(deadlines) if d <= now and i not in cancelled]
    return [str(i) for _, i in sorted(due)]


@pytest.mark.parametrize("count", [1, _POPS_BEFORE_SORTING, _POPS_BEFORE_SORTING + 1, 10_000])
@pytest.mark.parametrize("order", ["in order", "shuffled", "equal deadlines"])
def test_due_timers_come_out_in_order_and_cancelled_ones_never(count: int, order: str) -> None:
    rng = random.Random(count)
    if order == "equal deadlines":
        deadlines = [float(i // 7) for i in range(count)]
    else:
        deadlines = [float(i) for i in range(count)]
        if order == "shuffled":
            rng.shuffle(deadlines)
    heap = TimerHeap()
    fired, handles = _arm(heap, deadlines)
    cancelled = set(rng.sample(range(count), count // 5))
    for index in cancelled:
        handles[index].cancel()
    now = max(deadlines) * 0.6
    _fire(heap.pop_due(now))
    assert fired == _expected(deadlines, now, cancelled)
    assert all(handles[int(index)].cancelled for index in fired)
    # What is left still works as a heap: more timers, then everything due.
    more = [now + 0.5, now - 1.0, now + 0.25]
    _, extra = _arm(heap, more, fired, first=count)
    fired.clear()
    _fire(heap.pop_due(max(deadlines) + 1.0))
    everything = deadlines + more
    before = set(_expected(deadlines, now, cancelled))
    assert fired == [
        i for i in _expected(everything, max(everything), cancelled) if i not in before
    ]
    assert all(handle.cancelled for handle in extra)
    assert len(heap) == 0
    assert heap.next_deadline() is None


def test_many_due_at_once_keep_fifo_order_among_equal_deadlines() -> None:
    heap = TimerHeap()
    fired, _ = _arm(heap, [1.0] * 100 + [0.5] * 100)
    _fire(heap.pop_due(1.0))
    assert fired == [str(i) for i in range(100, 200)] + [str(i) for i in range(100)]


def test_a_timer_due_exactly_now_is_due_and_a_later_one_is_not() -> None:
    heap = TimerHeap()
    fired, _ = _arm(heap, [2.0] * 40 + [2.0000001] * 40)
    _fire(heap.pop_due(2.0))
    assert fired == [str(i) for i in range(40)]
    assert heap.next_deadline() == 2.0000001
    assert len(heap) == 40
