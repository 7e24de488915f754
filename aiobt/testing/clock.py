"""Virtual time: Sleep, Delay, Timeout and every ``anyio.sleep`` take no real time.

On trio, virtual time is trio's own ``MockClock(autojump_threshold=0)``, which anyio passes to
``trio.run``. On asyncio it is ``VirtualTimeEventLoop``, a selector event loop whose
``time()`` is virtual: when no callback is ready, instead of sleeping until the earliest
timer it polls for I/O without waiting and jumps the clock to that timer. Both behave the same
way: time stands still while any task can run, and jumps to the next deadline as soon as
every task waits. Durations are then exact, and a 30 s Timeout fires in microseconds.

``VirtualClock`` is the handle on either one::

    clock = VirtualClock()
    status = run_virtual(tree.tick_while_running, clock=clock, backend="trio")
    assert clock.current_time() == 30.0

Like trio's ``MockClock``, virtual time does not wait for threads or sockets: with the default
``autojump_threshold=0`` the clock jumps as soon as no task is ready, even if a thread is
about to call back. Give a threshold (real seconds of idleness before a jump) when a test
mixes timers with real I/O.
"""

from __future__ import annotations

__all__ = (
    "VirtualClock",
    "VirtualTimeEventLoop",
    "current_virtual_clock",
    "run_virtual",
)

import asyncio
import selectors
import weakref
from collections.abc import Awaitable, Callable, Mapping
from typing import TYPE_CHECKING, Any, TypeVar

import anyio

if TYPE_CHECKING:
    from _typeshed import FileDescriptorLike
    from trio.testing import MockClock

T = TypeVar("T")

#: The two anyio backends virtual time supports.
BACKENDS = ("asyncio", "trio")

#: asyncio's longest select() timeout (``asyncio.base_events.MAXIMUM_SELECT_TIMEOUT``): a
#: timeout this long was capped, so it does not come from the earliest timer.
_MAXIMUM_SELECT_TIMEOUT = 24 * 3600

#: MockClock -> the VirtualClock that made it, so that code running on trio can find it.
_TRIO_CLOCKS: weakref.WeakKeyDictionary[object, VirtualClock] = weakref.WeakKeyDictionary()


class VirtualClock:
    """A clock that only moves when every task waits, then jumps to the next deadline.

    One clock drives one run at a time (one event loop, or one ``trio.run``); its time starts
    at 0 and only grows, also across runs.

    Args:
        autojump_threshold: real seconds during which no task is ready before the clock jumps
            (0: at once). Raise it only for tests that wait on threads or sockets.

    Raises:
        ValueError: ``autojump_threshold`` is negative.
    """

    def __init__(self, *, autojump_threshold: float = 0.0) -> None:
        if autojump_threshold < 0:
            raise ValueError(f"autojump_threshold must be >= 0 (got {autojump_threshold!r})")
        self._autojump_threshold = float(autojump_threshold)
        #: The virtual time of asyncio runs (trio runs keep theirs in the MockClock).
        self._time = 0.0
        self._trio_clock: MockClock | None = None

    @property
    def autojump_threshold(self) -> float:
        """Real seconds of idleness before the clock jumps to the next deadline."""
        return self._autojump_threshold

    def current_time(self) -> float:
        """The virtual time now, in seconds (what ``anyio.current_time()`` returns)."""
        if self._trio_clock is not None:
            return self._trio_clock.current_time()
        return self._time

    def jump(self, seconds: float) -> None:
        """Move the clock forward by ``seconds``; timers now due fire at the next loop step.

        Raises:
            ValueError: ``seconds`` is negative.
        """
        if seconds < 0:
            raise ValueError(f"time can't go backwards (jump of {seconds!r} s)")
        if self._trio_clock is not None:
            self._trio_clock.jump(seconds)
        else:
            self._time += seconds

    # -- backends -----------------------------------------------------------------------------
    def new_event_loop(self) -> VirtualTimeEventLoop:
        """An asyncio event loop running on this clock (a ``loop_factory``)."""
        return VirtualTimeEventLoop(self)

    def trio_clock(self) -> MockClock:
        """The ``trio.testing.MockClock`` behind this clock on trio (made on first use).

        Raises:
            ModuleNotFoundError: trio is not installed.
        """
        if self._trio_clock is None:
            from trio.testing import MockClock

            clock = MockClock(autojump_threshold=self._autojump_threshold)
            if self._time:
                clock.jump(self._time)
            self._trio_clock = clock
            _TRIO_CLOCKS[clock] = self
        return self._trio_clock

    def backend_options(self, backend: str) -> dict[str, Any]:
        """The ``backend_options`` of ``anyio.run`` that run on this clock.

        Raises:
            ValueError: ``backend`` is neither ``"asyncio"`` nor ``"trio"``.
        """
        if backend == "asyncio":
            return {"loop_factory": self.new_event_loop}
        if backend == "trio":
            return {"clock": self.trio_clock()}
        raise ValueError(f"virtual time supports the backends {BACKENDS} (got {backend!r})")

    def anyio_backend(
        self, backend: str, options: Mapping[str, Any] | None = None
    ) -> tuple[str, dict[str, Any]]:
        """A value for anyio's ``anyio_backend`` pytest fixture: ``(name, options)``.

        Args:
            backend: ``"asyncio"`` or ``"trio"``.
            options: further backend options (e.g. ``{"debug": True}`` for asyncio).

        Raises:
            ValueError: an unknown backend, or ``options`` that set the clock or loop.
        """
        extra = dict(options or {})
        own = self.backend_options(backend)
        clash = sorted(set(own) & set(extra))
        if clash:
            raise ValueError(f"virtual time sets {clash} itself; leave them out of options")
        return backend, {**extra, **own}

    def __repr__(self) -> str:
        return f"<VirtualClock t={self.current_time():g}s>"


class _VirtualTimeSelector(selectors.BaseSelector):
    """A real selector whose waits are replaced by jumps of the virtual clock."""

    def __init__(self, clock: VirtualClock) -> None:
        self._selector = selectors.DefaultSelector()
        self._clock = clock
        self._loop: weakref.ReferenceType[VirtualTimeEventLoop] | None = None

    def register(
        self, fileobj: FileDescriptorLike, events: int, data: Any = None
    ) -> selectors.SelectorKey:
        return self._selector.register(fileobj, events, data)

    def unregister(self, fileobj: FileDescriptorLike) -> selectors.SelectorKey:
        return self._selector.unregister(fileobj)

    def modify(
        self, fileobj: FileDescriptorLike, events: int, data: Any = None
    ) -> selectors.SelectorKey:
        return self._selector.modify(fileobj, events, data)

    def get_map(self) -> Mapping[FileDescriptorLike, selectors.SelectorKey]:
        return self._selector.get_map()

    def close(self) -> None:
        self._selector.close()

    def select(self, timeout: float | None = None) -> list[tuple[selectors.SelectorKey, int]]:
        # The loop passes None when no timer is armed: only I/O (a thread calling back) can
        # wake it, so that wait is real. 0 means callbacks are ready: just poll.
        if timeout is None or timeout <= 0:
            return self._selector.select(timeout)
        threshold = self._clock.autojump_threshold
        events = self._selector.select(min(timeout, threshold))
        if events:
            return events
        clock = self._clock
        target = clock._time + timeout
        loop = self._loop() if self._loop is not None else None
        scheduled = getattr(loop, "_scheduled", None)
        if scheduled and timeout < _MAXIMUM_SELECT_TIMEOUT:
            # Land exactly on the deadline: now + (deadline - now) may round below it.
            target = max(clock._time, scheduled[0].when())
        clock._time = target
        return []


class VirtualTimeEventLoop(asyncio.SelectorEventLoop):
    """An asyncio event loop on virtual time: it never sleeps, it jumps to the next timer.

    ``time()`` is the virtual clock's; when nothing is ready the loop polls for I/O without
    blocking (or for at most the clock's ``autojump_threshold``) and moves the clock to the
    earliest timer. ``anyio.current_time()``, ``asyncio.sleep``, ``anyio.sleep``, cancel-scope
    deadlines and aiobt's timers all follow it.

    Args:
        clock: the clock to run on (a new ``VirtualClock`` by default); ``loop.clock``.
    """

    def __init__(self, clock: VirtualClock | None = None) -> None:
        self.clock = clock if clock is not None else VirtualClock()
        selector = _VirtualTimeSelector(self.clock)
        super().__init__(selector)
        selector._loop = weakref.ref(self)

    def time(self) -> float:
        return self.clock._time


def current_virtual_clock() -> VirtualClock | None:
    """The ``VirtualClock`` of the running event loop, or ``None`` on a real clock.

    Raises:
        RuntimeError: no asyncio or trio event loop is running in this thread.
    """
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        pass
    else:
        return loop.clock if isinstance(loop, VirtualTimeEventLoop) else None
    try:
        import trio
    except ModuleNotFoundError:  # pragma: no cover - trio is an optional dependency
        raise RuntimeError("current_virtual_clock() needs a running event loop") from None
    try:
        clock = trio.lowlevel.current_clock()
    except RuntimeError:
        raise RuntimeError("current_virtual_clock() needs a running event loop") from None
    return _TRIO_CLOCKS.get(clock)


def run_virtual(
    async_fn: Callable[..., Awaitable[T]],
    *args: object,
    backend: str = "asyncio",
    clock: VirtualClock | None = None,
    backend_options: Mapping[str, Any] | None = None,
) -> T:
    """``anyio.run(async_fn, *args)`` on virtual time; returns what ``async_fn`` returns.

    Args:
        async_fn: the coroutine function to run, e.g. ``tree.tick_while_running``.
        *args: its positional arguments.
        backend: ``"asyncio"`` or ``"trio"``.
        clock: the clock to run on (read ``clock.current_time()`` afterwards); a new one by
            default.
        backend_options: further options for the backend (e.g. ``{"debug": True}``).

    Raises:
        ValueError: an unknown backend, or options that set the clock or loop themselves.
        Exception: whatever ``async_fn`` raises.
    """
    clock = clock if clock is not None else VirtualClock()
    name, options = clock.anyio_backend(backend, backend_options)

    async def main() -> T:
        return await async_fn(*args)

    return anyio.run(main, backend=name, backend_options=options)
