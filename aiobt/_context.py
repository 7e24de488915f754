"""The state one tree shares with all its nodes: wake-up, task scope, timers, pending halts.

Nodes reach it as ``node._context``. It is private: users see it through ``Tree``.
"""

from __future__ import annotations

__all__ = ("PendingTask", "TreeContext")

import asyncio
from collections import deque
from collections.abc import Callable, Coroutine, Mapping
from typing import TYPE_CHECKING, Any

import anyio
import anyio.abc

from ._timers import TimerHandle, TimerQueue
from .errors import HaltTimeoutError, NodeExecutionError, TreeStateError

if TYPE_CHECKING:
    from .nodes.tree_node import TreeNode

StatusCallback = Callable[[float, "TreeNode", Any, Any], None]


class PendingTask:
    """A task whose node was halted: the tree awaits its end before running ``_onHalted``."""

    __slots__ = ("done", "error", "finished", "node")

    def __init__(self, node: TreeNode) -> None:
        self.node = node
        self.done = False
        #: An exception the task raised (during its cleanup, when it was halted).
        self.error: Exception | None = None
        #: Created only when someone waits for the end (halted tasks): most tasks never need it.
        self.finished: anyio.Event | None = None

    def mark_done(self) -> None:
        self.done = True
        if self.finished is not None:
            self.finished.set()

    async def wait(self) -> None:
        if not self.done:
            if self.finished is None:
                self.finished = anyio.Event()
            await self.finished.wait()


class TreeContext:
    """Shared by every node of one tree (subtrees included)."""

    def __init__(self, enums: Mapping[str, int], halt_timeout: float) -> None:
        self.enums = enums
        self.halt_timeout = halt_timeout
        #: Invariant: the same list object for the tree's whole life; nodes hold a reference.
        self.observers: list[StatusCallback] = []
        self.task_group: anyio.abc.TaskGroup | None = None
        #: The running asyncio loop when the tree runs on asyncio: coroutine actions then run
        #: as plain asyncio tasks (a third of the cost of a task-group task), tracked here.
        self.loop: asyncio.AbstractEventLoop | None = None
        self.native_tasks: set[asyncio.Task[Any]] = set()
        #: Set by emit_wake_up(); cleared by whoever consumes the wake-up.
        self.wake_flag = False
        #: True while the root is being ticked.
        self.ticking = False
        self._wake_event: anyio.Event | None = None
        #: Work left by halts, in order: a halted task to await, or an _onHalted to run.
        self.pending: deque[PendingTask | Callable[[], None]] = deque()
        #: Set while a settle() drains ``pending``; others wait for it instead of spinning.
        self._drained: anyio.Event | None = None
        #: An error raised outside any tick (a timer callback, a halt it caused); the next
        #: tick raises it, so it is never lost.
        self.background_error: Exception | None = None
        self.timers = TimerQueue(self)

    # -- wake-up ------------------------------------------------------------------------------
    def on_blackboard_write(self) -> None:
        """A blackboard of this tree was written by ``set``/``unset``. Outside a tick (another
        task, the user's code) that may change what a reactive node decides: wake the tree.
        Inside a tick the tick itself is the reader, so nothing is asked for."""
        if not self.ticking:
            self.emit_wake_up()

    def emit_wake_up(self) -> None:
        """Ask the tree to tick again as soon as possible."""
        self.wake_flag = True
        event = self._wake_event
        if event is not None:
            event.set()

    async def wait_wake_up(self, at_most: float | None) -> bool:
        """Wait until woken or ``at_most`` seconds passed; True if woken. Clears the flag."""
        if not self.wake_flag:
            event = self._wake_event = anyio.Event()
            try:
                if at_most is None:
                    await event.wait()
                else:
                    with anyio.move_on_after(at_most):
                        await event.wait()
            finally:
                self._wake_event = None
        woken = self.wake_flag
        self.wake_flag = False
        return woken

    # -- tasks and timers ---------------------------------------------------------------------
    def spawn(self, func: Callable[..., Coroutine[Any, Any, Any]], *args: object) -> None:
        """Start a task owned by the tree's scope."""
        group = self.task_group
        if group is None:
            raise TreeStateError(
                "this tree needs to run inside its scope to start tasks and timers: "
                "use `async with tree:` around tick_once()/tick_exactly_once(), "
                "or call tick_while_running(), which opens the scope itself"
            )
        group.start_soon(func, *args)

    def call_later(self, delay: float, callback: Callable[[], None]) -> TimerHandle:
        return self.timers.call_later(delay, callback)

    async def after_timers(self) -> None:
        """Called by the timer task after callbacks ran: finish the halts they caused."""
        if self.pending:
            try:
                await self.settle()
            except Exception as exc:
                self.fail(exc)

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
    def defer(self, callback: Callable[[], None]) -> None:
        """Run ``callback`` now, or after the halts still pending, to keep their order."""
        if self.pending:
            self.pending.append(callback)
        else:
            callback()

    async def settle(self) -> None:
        """Await every halted task (bounded by the halt timeout), then run what followed it.

        Errors are collected so that every pending halt is finished; the first is raised.
        Shielded: a cancelled caller still gets every cleanup and ``_onHalted`` done.
        """
        drained = self._drained
        if drained is not None:
            # Another settle (the timer task, or the tree) is draining the queue: wait for it.
            with anyio.CancelScope(shield=True):
                await drained.wait()
            if self.pending:
                await self.settle()
            return
        self._drained = drained = anyio.Event()
        first_error: BaseException | None = None
        try:
            with anyio.CancelScope(shield=True):
                while self.pending:
                    item = self.pending.popleft()
                    try:
                        if isinstance(item, PendingTask):
                            await self._await_task(item)
                        else:
                            item()
                    except Exception as exc:  # keep going: every halt must finish
                        if first_error is None:
                            first_error = exc
        finally:
            self._drained = None
            drained.set()
        if first_error is not None:
            raise first_error

    @property
    def settling(self) -> bool:
        """True while halted tasks are being awaited (by the tree or the timer task)."""
        return self._drained is not None

    async def _await_task(self, item: PendingTask) -> None:
        if not item.done:
            with anyio.move_on_after(self.halt_timeout):
                await item.wait()
        node = item.node
        if item.error is not None:
            raise self.wrap_halt_error(node, item.error)
        if not item.done:
            raise HaltTimeoutError(
                f"node '{node.full_path}' [{node.registration_id}] was halted but its task did "
                f"not finish within the halt timeout of {self.halt_timeout:g} s: does it catch "
                "the cancellation and keep running?"
            )

    @staticmethod
    def wrap_halt_error(node: TreeNode, exc: Exception) -> Exception:
        if isinstance(exc, NodeExecutionError):
            return exc
        wrapped = NodeExecutionError(node.full_path, node.registration_id, node.name, str(exc))
        wrapped.__cause__ = exc
        return wrapped
