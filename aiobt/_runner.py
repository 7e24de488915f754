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
import functools
import weakref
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

    __slots__ = ("__weakref__", "_driver", "_function", "_worker", "suspended")

    def __init__(self) -> None:
        #: Invariant: its frames hold no strong reference to the runner (``_serve``): the
        #: runner holds it, and a dropped tree must be freed by reference counting.
        self._worker: greenlet | None = None
        #: The greenlet of the coroutine awaiting ``run()``: where ``wait()`` switches to.
        #: Set on every switch into the worker, since an event loop may resume the driving
        #: coroutine from another greenlet than the one that started it.
        self._driver: greenlet | None = None
        #: The function the worker is to run next: handed over here rather than as an
        #: argument of the switch (greenlet keeps the first switch's arguments for the
        #: worker's whole life).
        self._function: Callable[[], object] | None = None
        #: True while the function run waits in ``wait()``: the tree must not change under
        #: it (wake-ups are queued, see ``TreeNode._wake``).
        self.suspended = False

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
            worker = self._worker = greenlet(functools.partial(_serve, weakref.ref(self)))
        # The worker runs in a copy of the caller's context: its context variables are seen
        # by the tick and by the tasks the tick starts.
        worker.gr_context = contextvars.copy_context()
        self._driver = getcurrent()
        self._function = function
        try:
            message: Any = worker.switch()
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
        # The worker's frame keeps ``message`` while it waits for the next run: emptied, it
        # keeps nothing alive (and no cycle goes through the error's traceback).
        error = message.error
        result: T = message.value  # type: ignore[assignment] # what function() returned
        message.error = message.value = None
        if error is not None:
            raise error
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
        self.suspended = True
        try:
            result: T = driver.switch(awaitable)
        finally:
            self.suspended = False
        return result


def _serve(runner: weakref.ref[SyncRunner]) -> None:
    """The worker's loop: run each function ``SyncRunner.run()`` hands over, send back
    ``_Done``.

    It holds its runner weakly, and nothing of a function once it returned: the runner
    holds the worker, and a strong reference from the worker's frame would make a cycle. A
    runner that is dropped drops its worker, which greenlet ends by raising
    ``GreenletExit`` where it waits.
    """
    while True:
        owner = runner()
        assert owner is not None  # its run() is waiting for this
        function = owner._function
        owner._function = None
        del owner
        try:
            assert function is not None
            done = _Done(function(), None)
        except GreenletExit:
            raise
        except BaseException as exc:  # the driver re-raises it in its own task
            done = _Done(None, exc)
        del function
        owner = runner()
        assert owner is not None
        driver = owner._driver
        del owner
        assert driver is not None
        driver.switch(done)
