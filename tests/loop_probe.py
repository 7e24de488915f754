"""What the running event loop does, counted instead of timed: how many callbacks / task
steps it runs, how long it is asked to block. Deterministic on a loaded machine, where CPU
and wall-clock times are not.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Iterator
from typing import Any

import sniffio
import trio
import trio.abc


@contextlib.contextmanager
def _instrumented(instrument: trio.abc.Instrument) -> Iterator[None]:
    trio.lowlevel.add_instrument(instrument)
    try:
        yield
    finally:
        trio.lowlevel.remove_instrument(instrument)


@contextlib.contextmanager
def counted_loop_steps() -> Iterator[list[int]]:
    """Count the steps the running loop takes in the block: on asyncio every callback it
    runs (a task step is one), on trio every task step. Yields ``[count]``."""
    steps = [0]
    if sniffio.current_async_library() == "trio":

        class Counter(trio.abc.Instrument):
            def before_task_step(self, task: trio.lowlevel.Task) -> None:
                steps[0] += 1

        with _instrumented(Counter()):
            yield steps
        return
    run = asyncio.Handle._run

    def counting_run(self: asyncio.Handle) -> None:
        steps[0] += 1
        run(self)

    asyncio.Handle._run = counting_run  # type: ignore[method-assign]
    try:
        yield steps
    finally:
        asyncio.Handle._run = run  # type: ignore[method-assign]


@contextlib.contextmanager
def recorded_io_waits() -> Iterator[list[float | None]]:
    """The timeouts the running loop blocks for I/O with in the block (``None``: until I/O
    comes): on asyncio what its selector is asked, on trio what ``before_io_wait`` reports."""
    waits: list[float | None] = []
    if sniffio.current_async_library() == "trio":

        class Recorder(trio.abc.Instrument):
            def before_io_wait(self, timeout: float) -> None:
                waits.append(timeout)

        with _instrumented(Recorder()):
            yield waits
        return
    selector: Any = asyncio.get_running_loop()._selector  # type: ignore[attr-defined]
    inner = getattr(selector, "_selector", selector)  # aiobt's virtual-time selector wraps one
    select = inner.select

    def recording_select(timeout: float | None = None) -> Any:
        waits.append(timeout)
        return select(timeout)

    inner.select = recording_select
    try:
        yield waits
    finally:
        del inner.select
