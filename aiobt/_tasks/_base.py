"""``ActionRun`` (one execution of a coroutine action) and the ``ActionTasks`` interface."""

from __future__ import annotations

__all__ = ("ActionRun", "ActionTasks", "NamedNode", "RunScope", "task_name")

import asyncio
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Coroutine
from typing import Any, Protocol

import anyio

from ..errors import HaltTimeoutError


class NamedNode(Protocol):
    """What the task layer knows of a node: how to name it in messages."""

    @property
    def full_path(self) -> str: ...
    @property
    def registration_id(self) -> str: ...
    @property
    def name(self) -> str: ...


class RunScope(Protocol):
    """The cancel scope of a run: anyio's, or trio's own on trio."""

    @property
    def cancelled_caught(self) -> bool: ...
    def cancel(self, reason: str | None = None) -> None: ...


class ActionRun:
    """One execution of a coroutine action, from its start to the end of its task."""

    __slots__ = (
        "_end_waiters",
        "_reason",
        "_start_waiters",
        "abandoned",
        "done",
        "error",
        "fatal",
        "given_up",
        "halted",
        "inline",
        "interrupted",
        "name",
        "node",
        "on_done",
        "owner",
        "scope",
        "started",
        "task",
        "value",
    )

    def __init__(
        self,
        node: NamedNode,
        on_done: Callable[[ActionRun], None] | None,
        name: str | None = None,
    ) -> None:
        self.node = node
        #: Called once, in the task, when the task has ended (however it ended).
        self.on_done = on_done
        #: The task's name (a node that starts many runs passes the one it keeps).
        self.name = task_name(node) if name is None else name
        self._reason: str | None = None
        #: The ActionTasks that started it (it leaves their ``live`` set when it ends).
        self.owner: ActionTasks | None = None
        #: The coroutine ran its first step (it suspended, or it ended).
        self.started = False
        #: The task ended; then exactly one of value/error/fatal/interrupted/halted tells how.
        self.done = False
        self.value: object = None
        #: An exception the coroutine raised (during its cleanup too, when it was halted).
        self.error: Exception | None = None
        #: A BaseException that is not a cancellation (KeyboardInterrupt, SystemExit): the
        #: tree halts everything and re-raises it as it is.
        self.fatal: BaseException | None = None
        #: The task was cancelled from outside the tree (its scope, the caller's scope):
        #: it has no result, and the tree is about to see the cancellation itself.
        self.interrupted = False
        #: The tree cancelled it (a halt).
        self.halted = False
        #: The tree stopped waiting for it (halt timeout): a cancellation thrown into it after
        #: this closes its coroutine instead (see ``_body._Forward``).
        self.given_up = False
        #: Its coroutine was closed that way.
        self.abandoned = False
        #: The tick that started it is waiting for its first step: don't wake the tree.
        self.inline = False
        self.scope: RunScope | None = None
        #: The backend's task object. asyncio keeps only weak references to its tasks: this
        #: one (``ActionTasks.live`` holds the run) keeps a pending task from being collected.
        self.task: object = None
        self._start_waiters: list[Callable[[], None]] | None = None
        self._end_waiters: list[Callable[[], None]] | None = None

    @property
    def cancel_reason(self) -> str:
        """The reason the tree's halt gives its cancellation, to tell it from others (made
        when first asked for: most runs are never halted)."""
        reason = self._reason
        if reason is None:
            reason = self._reason = f"aiobt halted {self.name} #{id(self):x}"
        return reason

    def first_step_done(self) -> None:
        if not self.started:
            self.started = True
            _call_all(self._start_waiters)
            self._start_waiters = None

    def finish(self) -> None:
        self.done = True
        # The task holds the run (through its body) until it ends, and the node holds it
        # until its next tick: links back to them would be cycles keeping a dropped tree.
        self.task = None
        if not self.started:
            self.first_step_done()
        if self._end_waiters is not None:
            _call_all(self._end_waiters)
            self._end_waiters = None
        owner = self.owner
        if owner is not None:
            self.owner = None
            owner.live.discard(self)
        on_done = self.on_done
        if on_done is not None:
            self.on_done = None  # called once
            on_done(self)

    def add_waiter(self, callback: Callable[[], None], *, started: bool = False) -> None:
        """``callback()`` once the run has ended (or, with ``started``, taken its first
        step). Only for a run that has not yet."""
        if started:
            if self._start_waiters is None:
                self._start_waiters = []
            self._start_waiters.append(callback)
        else:
            if self._end_waiters is None:
                self._end_waiters = []
            self._end_waiters.append(callback)

    def cancel(self) -> None:
        """Ask the task to stop: its own cancel scope is cancelled (shields are honoured)."""
        self.halted = True
        owner = self.owner
        if owner is not None and not self.done:
            owner.cancel(self)

    def timeout_error(self, halt_timeout: float) -> HaltTimeoutError:
        node = self.node
        return HaltTimeoutError(
            f"node '{node.full_path}' [{node.registration_id}] was halted but its task "
            f"{self.name!r} did not finish within the halt timeout of {halt_timeout:g} s: "
            "does it catch the cancellation and keep running?"
        )


async def wait_runs(runs: list[ActionRun], limit: float, *, started: bool = False) -> None:
    """Wait until every run has ended, at most ``limit`` seconds in all.

    Shielded: a cancelled caller still waits, so that no cleanup is cut short; a native
    asyncio cancellation is held back and re-raised once the wait is over, as anyio's is.
    With ``started``, wait only for their first step, not shielded: a cancellation of the
    caller stops the tick that waits.
    """
    remaining = [run for run in runs if not (run.started if started else run.done)]
    if not remaining:
        return
    event = anyio.Event()
    count = len(remaining)

    def one_more() -> None:
        nonlocal count
        count -= 1
        if count == 0:
            event.set()

    for run in remaining:
        run.add_waiter(one_more, started=started)
    if started:
        await event.wait()
        return
    deadline = math.inf if math.isinf(limit) else anyio.current_time() + limit
    held: BaseException | None = None
    while not event.is_set():
        try:
            with anyio.CancelScope(shield=True, deadline=deadline):
                await event.wait()
        except asyncio.CancelledError as exc:
            # Only a native cancellation (task.cancel(), asyncio.timeout) gets through a
            # shield; keep waiting and raise it at the end.
            if held is None:
                held = exc
            continue
        break
    if held is not None:
        raise held


def task_name(node: NamedNode) -> str:
    """The name of the task that runs ``node``'s action."""
    return f"aiobt action {node.full_path!r}"


def _call_all(callbacks: list[Callable[[], None]] | None) -> None:
    if callbacks:
        for callback in callbacks:
            callback()


class ActionTasks(ABC):
    """The tasks of one tree's coroutine actions, on one backend."""

    def __init__(self) -> None:
        #: Runs whose task has not ended.
        self.live: set[ActionRun] = set()

    @abstractmethod
    def start(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        """Start ``coro`` in a task of the tree's scope; ``run`` follows it."""

    def cancel(self, run: ActionRun) -> None:
        """Cancel the scope the run's task entered (``run.cancel()`` calls this)."""
        scope = run.scope
        if scope is not None:
            scope.cancel(run.cancel_reason)

    def _track(self, run: ActionRun) -> None:
        """Keep ``run`` in ``live`` until its task ends (``ActionRun.finish``)."""
        run.owner = self
        self.live.add(run)

    async def wait_started(self, run: ActionRun) -> None:
        """Wait until the coroutine took its first step (non-eager backends)."""
        if not run.started:
            await wait_runs([run], math.inf, started=True)

    async def close(self, halt_timeout: float) -> list[ActionRun]:
        """The tree's scope is closing: every live run was cancelled already. Wait for their
        end; those still alive after ``halt_timeout`` are given up (their coroutine is closed
        at their next cancellation) and waited for again. Returns the runs that did not end
        within the halt timeout."""
        live = list(self.live)
        if not live:
            return []
        for run in live:
            run.cancel()
        await wait_runs(live, halt_timeout)
        late = [run for run in live if not run.done]
        for run in late:
            run.given_up = True
        if late:
            await wait_runs(late, math.inf)
        return late
