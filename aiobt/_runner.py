"""Synchronous tree code that can wait for the event loop: a tick, a halt.

The tick is synchronous (docs/design.md says why), yet halting a coroutine action in the
middle of a tick must wait for the action's cleanup before the next node is ticked. The
runner gives the synchronous code a place to wait without becoming async: it runs in a
greenlet, and ``wait(awaitable)`` switches to the coroutine that drives it, which awaits the
awaitable in its own task and switches back with the result (the pattern SQLAlchemy's
asyncio layer uses). Nothing is polled and no thread is involved; both backends work,
because the awaiting happens in the driving coroutine, in the tree's own task.

One worker greenlet per tree is kept for the tree's life: creating one per tick costs
several microseconds, a switch a fraction of one.
"""

from __future__ import annotations

__all__ = ("SyncRunner",)

import contextvars
from collections.abc import Awaitable, Callable
from typing import Any, TypeVar

from greenlet import GreenletExit, getcurrent, greenlet

from .errors import TreeStateError

T = TypeVar("T")


class _Done:
    """What the worker sends back when the function it ran has returned or raised."""

    __slots__ = ("error", "value")

    def __init__(self, value: object, error: BaseException | None) -> None:
        self.value = value
        self.error = error


class SyncRunner:
    """Runs one synchronous function at a time in a worker greenlet; see the module doc."""

    __slots__ = ("_driver", "_worker", "on_resume", "on_suspend")

    def __init__(self) -> None:
        self._worker: greenlet | None = None
        #: The greenlet of the coroutine awaiting ``run()``: where ``wait()`` switches to.
        #: Set on every switch into the worker, since an event loop may resume the driving
        #: coroutine from another greenlet than the one that started it.
        self._driver: greenlet | None = None
        #: Called around each wait, in the worker: the tree marks itself suspended there.
        self.on_suspend: Callable[[], None] | None = None
        self.on_resume: Callable[[], None] | None = None

    @property
    def running(self) -> bool:
        """True while a ``run()`` is in progress (running or waiting)."""
        return self._driver is not None

    def in_worker(self) -> bool:
        """True when called from the function ``run()`` is running: ``wait()`` may be used."""
        worker = self._worker
        return worker is not None and self._driver is not None and getcurrent() is worker

    async def run(self, function: Callable[[], T]) -> T:
        """Run ``function()`` in the worker, serving its waits; return or raise its result."""
        if self._driver is not None:
            raise TreeStateError(
                "this tree is already being ticked or halted by another task: a tree is "
                "driven by one task at a time"
            )
        worker = self._worker
        if worker is None or worker.dead:
            worker = self._worker = greenlet(self._serve)
        # The worker runs in a copy of the caller's context: its context variables are seen
        # by the tick and by the tasks the tick starts.
        worker.gr_context = contextvars.copy_context()
        self._driver = getcurrent()
        try:
            message: Any = worker.switch(function)
            while type(message) is not _Done:
                try:
                    value = await message
                except BaseException as exc:  # noqa: PERF203 - the waiting code re-raises it
                    self._driver = getcurrent()
                    message = worker.throw(exc)
                else:
                    self._driver = getcurrent()
                    message = worker.switch(value)
        finally:
            self._driver = None
        if message.error is not None:
            error = message.error
            message.error = None  # no reference cycle through the traceback
            raise error
        result: T = message.value  # type: ignore[assignment] # what function() returned
        return result

    def wait(self, awaitable: Awaitable[T]) -> T:
        """From the worker: suspend until the driver has awaited ``awaitable``; its result.

        Raises what awaiting it raised (a cancellation included).
        """
        driver = self._driver
        if driver is None or getcurrent() is not self._worker:
            raise AssertionError(
                "SyncRunner.wait() called outside the runner: this is a bug in aiobt, "
                "please report it"
            )
        if self.on_suspend is not None:
            self.on_suspend()
        try:
            result: T = driver.switch(awaitable)
        finally:
            if self.on_resume is not None:
                self.on_resume()
        return result

    def _serve(self, function: Callable[[], object]) -> None:
        while True:
            try:
                done = _Done(function(), None)
            except GreenletExit:
                raise
            except BaseException as exc:  # the driver re-raises it in its own task
                done = _Done(None, exc)
            driver = self._driver
            assert driver is not None
            function = driver.switch(done)
