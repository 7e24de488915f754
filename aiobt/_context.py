"""The state one tree shares with all its nodes: wake-ups, action tasks, timers, halts.

Nodes reach it as ``node._context``. It is private: users see it through ``Tree``.
The runtime core imports one way: ``_timers``, ``_runner`` and ``_tasks`` know nothing of
the context, the context knows nodes only through the small protocols below, and nodes
import the context.
"""

from __future__ import annotations

__all__ = ("TreeContext",)

import asyncio
import functools
import math
import time
import weakref
from collections.abc import Callable, Coroutine, Mapping
from typing import Any, Protocol, TypeVar

import anyio
import anyio.abc
import anyio.lowlevel

from ._runner import SyncRunner
from ._tasks import ActionRun, ActionTasks, create_action_tasks
from ._tasks._base import NamedNode, wait_runs
from ._timers import TimerHandle, TimerHeap
from .errors import NodeExecutionError, TreeStateError

StatusCallback = Callable[[float, Any, Any, Any], None]
T = TypeVar("T")


def check_halt_timeout(seconds: object) -> float:
    """A valid halt timeout (seconds, >= 0, ``inf`` allowed), or a ValueError saying why."""
    if not isinstance(seconds, (int, float)) or isinstance(seconds, bool):
        raise TypeError(f"halt_timeout must be a number of seconds (got {seconds!r})")
    if math.isnan(seconds) or seconds < 0:
        raise ValueError(f"halt_timeout must be a number of seconds >= 0 (got {seconds!r})")
    return float(seconds)


class Service(Protocol):
    """Something that serves while the tree's scope is open (the Groot2 publisher)."""

    async def serve(self) -> None: ...
    def close(self) -> None: ...


class _Wakeable(Protocol):
    def _wake(self) -> None: ...


class _Halt:
    """The work of one halt: the tasks it cancelled, and what must run after their end."""

    __slots__ = ("errors", "fatal", "queue", "runs")

    def __init__(self) -> None:
        self.runs: list[ActionRun] = []
        #: ``_onHalted`` scripts that came after a cancelled task: they wait for its end.
        self.queue: list[Callable[[], None]] = []
        self.errors: list[Exception] = []
        self.fatal: BaseException | None = None


class TreeContext:
    """Shared by every node of one tree (subtrees included)."""

    def __init__(self, enums: Mapping[str, int], halt_timeout: float) -> None:
        self.enums = enums
        self.halt_timeout = check_halt_timeout(halt_timeout)
        #: Wall-clock time minus the loop's clock, taken when the scope opened: observer
        #: timestamps follow the loop's clock (virtual under aiobt.testing) from there.
        self._epoch_offset: float | None = None
        #: Invariant: the same list object for the tree's whole life; nodes hold a reference.
        self.observers: list[StatusCallback] = []
        self.task_group: anyio.abc.TaskGroup | None = None
        #: The action tasks of the open scope (None outside ``async with tree``).
        self.tasks: ActionTasks | None = None
        #: The running asyncio loop when the tree runs on asyncio (its clock is the timers').
        self.loop: asyncio.AbstractEventLoop | None = None
        #: Ticks and halts run in this runner when the tree has coroutine actions, so that a
        #: halt inside a tick can wait for a cleanup before the tick goes on.
        self.runner = SyncRunner()
        self.uses_runner = False
        #: A wake-up as BT.CPP has it (a task ended, a timer fired, a node asked): kept until
        #: a tick loop has served it, so tick_once() ticks again after a tick that returned
        #: RUNNING while one was pending.
        self.wake_flag = False
        #: A blackboard was written from outside a tick: the waiting loops wake up, and the
        #: next tick reads it (no re-tick of its own, as BT.CPP's blackboard has no signal).
        self.outside_write = False
        #: True from the start of a tick to its end (suspended or not).
        self.ticking = False
        #: While a tick or halt waits for the event loop (a cleanup, a first step: the
        #: runner is ``suspended``), wake-ups of nodes are queued here so the tree never
        #: changes under it.
        self.late_wakes: list[_Wakeable] = []
        self._wake_event: anyio.Event | None = None
        self._halt_depth = 0
        self._halt = _Halt()
        #: Halts that could not wait where they happened (outside the runner): the tree
        #: finishes them at its next tick, halt or scope exit.
        self._unsettled: list[_Halt] = []
        #: A native asyncio cancellation that arrived while a halt waited: raised once the
        #: halt is over.
        self.held_cancel: BaseException | None = None
        #: An error raised outside any tick (a timer callback); the next tick raises it.
        self.background_error: Exception | None = None
        self.timers = TimerHeap()
        self._timers_changed: anyio.Event | None = None
        self._timers_served = False
        #: Timer callbacks due while the runner was busy; its holder fires them.
        self._late_timers: list[Callable[[], None]] = []
        #: Served while the scope is open, closed with it.
        self.services: list[Service] = []
        #: Set when the runner becomes free, for those waiting in ``run_exclusive``.
        self._idle: anyio.Event | None = None

    # -- scope --------------------------------------------------------------------------------
    def open(self, task_group: anyio.abc.TaskGroup, loop: asyncio.AbstractEventLoop | None) -> None:
        self.task_group = task_group
        self.loop = loop
        self.tasks = create_action_tasks(task_group)
        self._epoch_offset = time.time() - self.now()
        for service in self.services:
            task_group.start_soon(service.serve)

    def observer_time(self) -> float:
        """The timestamp of a status change: the loop's clock, anchored to the wall clock
        when the scope opened (plain wall-clock time outside the scope)."""
        offset = self._epoch_offset
        if offset is None:
            return time.time()
        return offset + self.now()

    def add_service(self, service: Service) -> None:
        """Serve ``service`` while the scope is open (from now, if it is); close it with
        the scope."""
        self.services.append(service)
        if self.task_group is not None:
            self.task_group.start_soon(service.serve)

    def remove_service(self, service: Service) -> None:
        if service in self.services:
            self.services.remove(service)

    def close(self) -> None:
        for service in list(self.services):
            service.close()
        self.services.clear()
        self._epoch_offset = None
        self.task_group = None
        self.tasks = None
        self.loop = None
        self.timers.clear()
        self._late_timers.clear()
        self._timers_served = False
        self._timers_changed = None

    # -- wake-ups -----------------------------------------------------------------------------
    def on_blackboard_write(self) -> None:
        """A blackboard of this tree was written by ``set``/``unset``. Outside a tick (another
        task, the user's code) that may change what a reactive node decides: wake the tree.
        Inside a tick the tick itself is the reader, so nothing is asked for."""
        if not self.ticking:
            self.outside_write = True
            event = self._wake_event
            if event is not None:
                event.set()

    def emit_wake_up(self) -> None:
        """Ask the tree to tick again as soon as possible."""
        if self.wake_flag:
            # Asked for already: the waiting loop's event was set then (it is made only
            # while the flag is down). 10,000 timers firing together ask once.
            return
        self.wake_flag = True
        event = self._wake_event
        if event is not None:
            event.set()

    def apply_late_wakes(self) -> None:
        late = self.late_wakes
        while late:
            self.late_wakes = []
            for node in late:
                node._wake()
            late = self.late_wakes

    async def wait_wake_up(self, at_most: float | None) -> bool:
        """Wait until woken or ``at_most`` seconds passed; True if woken. Serves the wake-up."""
        if not (self.wake_flag or self.outside_write):
            event = self._wake_event = anyio.Event()
            try:
                if at_most is None:
                    await event.wait()
                else:
                    with anyio.move_on_after(at_most):
                        await event.wait()
            finally:
                self._wake_event = None
        woken = self.wake_flag or self.outside_write
        self.wake_flag = self.outside_write = False
        return woken

    # -- tasks and timers ---------------------------------------------------------------------
    def _require_scope(self) -> anyio.abc.TaskGroup:
        group = self.task_group
        if group is None:
            raise TreeStateError(
                "this tree needs to run inside its scope to start tasks and timers: "
                "use `async with tree:` around tick_once()/tick_exactly_once(), "
                "or call tick_while_running(), which opens the scope itself"
            )
        return group

    def spawn(self, func: Callable[..., Coroutine[Any, Any, Any]], *args: object) -> None:
        """Start a task owned by the tree's scope."""
        self._require_scope().start_soon(func, *args)

    def start_action(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        """Start a coroutine action; return once its first step ran (when it can wait)."""
        self._require_scope()
        tasks = self.tasks
        assert tasks is not None
        run.inline = True
        try:
            tasks.start(run, coro)
            if not run.started and self.runner.in_worker():
                self.runner.wait(tasks.wait_started(run))
        finally:
            run.inline = False

    def now(self) -> float:
        # On asyncio, the loop's clock is what anyio.current_time() reads (virtual-time loops
        # included), without the backend lookup anyio does on every call.
        loop = self.loop
        return loop.time() if loop is not None else anyio.current_time()

    def call_later(self, delay: float, callback: Callable[[], None]) -> TimerHandle:
        """Run ``callback`` (sync, in the timer task, never inside a tick) after ``delay`` s."""
        # now(), inlined: arming 10,000 Sleeps in one tick is 10,000 of these.
        loop = self.loop
        now = loop.time() if loop is not None else anyio.current_time()
        handle, earliest = self.timers.push(now + delay if delay > 0.0 else now, callback)
        if not self._timers_served:
            self.spawn(_serve_timers, weakref.ref(self))
            self._timers_served = True
        elif earliest and self._timers_changed is not None:
            self._timers_changed.set()
        return handle

    def _next_timer_wait(self) -> tuple[anyio.Event, float | None]:
        """For the timer task: the event a change of the heap sets, and the deadline to wait
        for (None: none is armed)."""
        changed = self._timers_changed = anyio.Event()
        return changed, self.timers.next_deadline()

    def _fire_due(self) -> Coroutine[Any, Any, None] | None:
        """For the timer task: fire the timers that are due, or keep them for the tick or
        halt in progress; what to await when they must run in the runner."""
        due = self.timers.pop_due(self.now())
        if not due:
            return None
        if not self.uses_runner:
            self._fire(due)  # nothing in such a tree ever waits
        elif self.runner.running:
            # A tick or halt is in progress (waiting for a cleanup): it fires these when it
            # is over, so that nothing changes the tree under it.
            self._late_timers.extend(due)
        else:
            return self.run_exclusive(functools.partial(self._fire, due))
        return None

    def _timers_stopped(self) -> None:
        self._timers_served = False
        self._timers_changed = None

    def _fire(self, callbacks: list[Callable[[], None]]) -> None:
        for callback in callbacks:
            try:
                callback()
            except Exception as exc:  # noqa: PERF203 - the next tick raises it
                self.fail(exc)

    async def run_exclusive(self, function: Callable[[], T]) -> T:
        """Run ``function`` in the runner, after whatever runs there now (the timer task's
        halt, a tick): one piece of the tree's code at a time. Timers that fired meanwhile
        are fired right after it, before anyone else runs."""
        runner = self.runner
        while runner.running:
            idle = self._idle
            if idle is None:
                idle = self._idle = anyio.Event()
            await idle.wait()
        try:
            result = await runner.run(function)
        finally:
            try:
                while self._late_timers:
                    due, self._late_timers = self._late_timers, []
                    with anyio.CancelScope(shield=True):
                        await runner.run(functools.partial(self._fire, due))
            finally:
                runner.suspended = False
                if self.late_wakes:
                    self.apply_late_wakes()
                idle = self._idle
                if idle is not None:
                    self._idle = None
                    idle.set()
        return result

    def fail(self, exc: Exception) -> None:
        """Keep an error raised outside a tick for the next tick to raise; wake the tree."""
        if self.background_error is None:
            self.background_error = exc
        self.emit_wake_up()

    def raise_background_error(self) -> None:
        error = self.background_error
        if error is not None:
            self.background_error = None
            raise error

    # -- halts --------------------------------------------------------------------------------
    # A halt is everything done from the outermost ``hold_halts()`` to its ``release_halts()``
    # (a node's halt_node(), a control halting several children). Tasks it cancels are
    # awaited together, within one halt timeout, when it is released; the ``_onHalted``
    # scripts that came after a cancelled task run after that, in their order. Errors are
    # collected so that everything is halted, then the first is raised.

    def hold_halts(self) -> None:
        self._halt_depth += 1

    def release_halts(self) -> None:
        depth = self._halt_depth = self._halt_depth - 1
        if depth == 0:
            halt = self._halt
            if halt.runs or halt.queue or halt.errors or halt.fatal is not None:
                self._halt = _Halt()
                self._finish(halt)

    def halt_action(self, run: ActionRun) -> None:
        """Cancel a RUNNING action's task as part of the current halt."""
        run.cancel()
        self._halt.runs.append(run)

    def after_halts(self, callback: Callable[[], None]) -> None:
        """Run ``callback`` now, or after the tasks this halt cancelled, to keep the order.

        Its exception is kept for the end of the halt."""
        halt = self._halt
        if halt.runs and self._halt_depth:
            halt.queue.append(callback)
            return
        try:
            callback()
        except Exception as exc:
            halt.errors.append(exc)

    def halt_failed(self, node: NamedNode, exc: Exception) -> None:
        """A node's ``halt()`` raised: keep halting the others, report it at the end."""
        self._halt.errors.append(wrap_error(node, exc))

    def flush_halts(self) -> None:
        """Inside a halt, before it ticks a node (TryCatch's catch child): wait for what it
        cancelled so far and run the ``_onHalted`` scripts behind it. Errors wait for the
        end of the halt."""
        halt = self._halt
        if (halt.runs or halt.queue) and self._wait_for(halt):
            self._drain(halt)

    def _wait_for(self, halt: _Halt) -> bool:
        """Wait for the halt's cancelled tasks; False if it can't wait here."""
        waiting = [run for run in halt.runs if not run.done]
        if not waiting:
            return True
        if not self.runner.in_worker():
            return False
        try:
            self.runner.wait(wait_runs(waiting, self.halt_timeout))
        except asyncio.CancelledError as exc:  # a native cancellation held back by the wait
            self.held_cancel = exc
        return True

    def _finish(self, halt: _Halt) -> None:
        waited = any(not run.done for run in halt.runs)
        if not self._wait_for(halt):
            self._unsettled.append(halt)  # the tree finishes it (``settle``)
            return
        self._complete(halt)
        if waited and self.ticking:
            # No node is ticked after a cancellation that came while the halt waited.
            held = self.held_cancel
            if held is not None:
                self.held_cancel = None
                raise held
            self.runner.wait(anyio.lowlevel.checkpoint_if_cancelled())

    def _drain(self, halt: _Halt) -> None:
        """The halt's tasks ended (or timed out): record how, run what waited for them."""
        errors = halt.errors
        runs, halt.runs = halt.runs, []
        queue, halt.queue = halt.queue, []
        for run in runs:
            if run.fatal is not None and halt.fatal is None:
                halt.fatal = run.fatal
            if run.error is not None:
                errors.append(wrap_error(run.node, run.error))
            elif not run.done:
                errors.append(run.timeout_error(self.halt_timeout))
                run.given_up = True
        for callback in queue:
            try:
                callback()
            except Exception as exc:  # noqa: PERF203 - every callback must run
                errors.append(exc)

    def _complete(self, halt: _Halt) -> None:
        self._drain(halt)
        errors = halt.errors
        if halt.fatal is not None:
            raise halt.fatal
        if errors:
            raise errors[0]

    @property
    def unsettled(self) -> bool:
        return bool(self._unsettled)

    async def settle(self) -> None:
        """Finish the halts that happened outside the runner: await their tasks, then run
        what followed them. Shielded; the first error is raised once all are done."""
        first: Exception | None = None
        while self._unsettled:
            halt = self._unsettled.pop(0)
            try:
                await wait_runs([run for run in halt.runs if not run.done], self.halt_timeout)
            except asyncio.CancelledError as exc:  # native: held back by the wait
                self.held_cancel = exc
            try:
                self._complete(halt)
            except Exception as exc:
                if first is None:
                    first = exc
        if first is not None:
            raise first


async def _serve_timers(tree: weakref.ref[TreeContext]) -> None:
    """The timer task of a tree's scope: wait for the earliest deadline (or a change of the
    heap), fire what is due, again.

    It holds the tree's context weakly while it waits: it is cancelled there when the scope
    closes, and anyio keeps such a cancellation in a reference cycle (on asyncio) that holds
    the frames it went through; a strong reference in this frame would then keep the tree
    for the garbage collector.
    """
    try:
        while True:
            context = tree()
            if context is None:
                return
            changed, deadline = context._next_timer_wait()
            del context
            if deadline is None:
                await changed.wait()
                continue
            with anyio.move_on_at(deadline):
                await changed.wait()
            context = tree()
            if context is None:
                return
            exclusive = context._fire_due()
            del context
            if exclusive is not None:
                await exclusive
                del exclusive
    finally:
        context = tree()
        if context is not None:
            context._timers_stopped()
        del context


def wrap_error(node: NamedNode, exc: Exception) -> Exception:
    """``exc`` as the ``NodeExecutionError`` naming ``node`` (unless it already names one)."""
    if isinstance(exc, NodeExecutionError):
        return exc
    wrapped = NodeExecutionError(node.full_path, node.registration_id, node.name, str(exc))
    wrapped.__cause__ = exc
    return wrapped
