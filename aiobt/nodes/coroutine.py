"""Actions that stay RUNNING across ticks: StatefulActionNode (polled callbacks) and
CoroActionNode (an ``async def``: RUNNING while its task is pending).

BT.CPP include/behaviortree_cpp/action_node.h (StatefulActionNode, CoroActionNode).
"""

from __future__ import annotations

__all__ = ("CoroActionNode", "StatefulActionNode", "may_suspend")

import asyncio
import dis
import functools
import types
from collections.abc import Callable, Coroutine
from typing import Any

import anyio

from .._context import PendingTask, TreeContext
from ..errors import LogicError
from ..status import NodeStatus
from .leaf import ActionNodeBase, to_status
from .tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class StatefulActionNode(ActionNodeBase):
    """An action polled on every tick.

    - from IDLE the tick calls ``on_start()``;
    - while RUNNING it calls ``on_running()``;
    - halting a RUNNING node calls ``on_halted()``.

    ``on_start``/``on_running`` return a status (or ``True``/``None`` for SUCCESS, ``False``
    for FAILURE); IDLE is an error.
    """

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._halt_requested = False

    @property
    def is_halt_requested(self) -> bool:
        return self._halt_requested

    def on_start(self) -> NodeStatus:
        raise NotImplementedError(f"{type(self).__name__}.on_start() is not implemented")

    def on_running(self) -> NodeStatus:
        raise NotImplementedError(f"{type(self).__name__}.on_running() is not implemented")

    def on_halted(self) -> None:
        """Called when the node is halted while RUNNING."""

    def tick(self) -> NodeStatus:
        status = self.status
        if status is IDLE:
            self._halt_requested = False
            result = to_status(self.on_start(), self)
            if result is IDLE:
                raise LogicError("StatefulActionNode::on_start() must not return IDLE")
            return result
        if status is RUNNING:
            result = to_status(self.on_running(), self)
            if result is IDLE:
                raise LogicError("StatefulActionNode::on_running() must not return IDLE")
            return result
        return status

    def halt(self) -> None:
        self._halt_requested = True
        if self.status is RUNNING:
            self.on_halted()
        self.reset_status()


# Bytecode that can hand control back to the event loop.
_SUSPENDING_OPS = frozenset(
    {"GET_AWAITABLE", "GET_AITER", "GET_ANEXT", "BEFORE_ASYNC_WITH", "SEND", "YIELD_FROM"}
)


@functools.lru_cache(maxsize=4096)
def _code_may_suspend(code: types.CodeType) -> bool:
    return any(ins.opname in _SUSPENDING_OPS for ins in dis.get_instructions(code))


def may_suspend(function: Callable[..., Any]) -> bool:
    """False when ``function`` is an ``async def`` with no ``await``/``async for``/``async with``
    at all: its coroutine is guaranteed to finish without suspending."""
    target: Any = function
    while True:
        if isinstance(target, functools.partial):
            target = target.func
        elif isinstance(target, types.MethodType):
            target = target.__func__
        else:
            break
    code = getattr(target, "__code__", None)
    if not isinstance(code, types.CodeType):
        return True
    return _code_may_suspend(code)


class _Run(PendingTask):
    """One execution of a coroutine action: an asyncio task, or a task-group task in its own
    cancel scope on other backends."""

    __slots__ = ("halted", "result", "scope", "task")

    def __init__(self, node: CoroActionNode) -> None:
        super().__init__(node)
        self.result: NodeStatus = FAILURE
        self.halted = False
        self.task: asyncio.Task[object] | None = None
        self.scope: anyio.CancelScope | None = None

    def cancel(self) -> None:
        self.halted = True
        if self.task is not None:
            self.task.cancel()
        elif self.scope is not None:
            self.scope.cancel()


CoroFunction = Callable[[Any], Coroutine[Any, Any, object]]


class CoroActionNode(ActionNodeBase):
    """An ``async def fn(node)`` action: RUNNING while its task is pending.

    - The first tick starts the coroutine. A coroutine function with no ``await`` in it runs
      to its end in that tick and no task is created; any other starts a task in the tree's
      scope and the node is RUNNING.
    - While the task is pending, ticks return RUNNING. When it ends, the tree is woken at
      once and the next tick returns its result: a NodeStatus, ``True``/``None`` (SUCCESS) or
      ``False`` (FAILURE). An exception is raised from that tick as a ``NodeExecutionError``.
    - Halting cancels the task; the tree awaits the end of its cleanup (``finally``,
      ``except`` cancellation) within its halt timeout, then runs ``_onHalted``.

    Subclass and override ``run()``, or register a function with ``register_simple_action``.
    """

    def __init__(self, name: str, config: NodeConfig, function: CoroFunction | None = None) -> None:
        super().__init__(name, config)
        self._function = function
        self._run: _Run | None = None
        self._sync = not may_suspend(function if function is not None else type(self).run)

    async def run(self) -> object:
        """The action. Default: the registered function, called with this node."""
        if self._function is None:
            raise NotImplementedError(f"{type(self).__name__}.run() is not implemented")
        return await self._function(self)

    def _coroutine(self) -> Coroutine[Any, Any, object]:
        if self._function is not None and type(self).run is CoroActionNode.run:
            return self._function(self)
        return self.run()

    def tick(self) -> NodeStatus:
        run = self._run
        if run is None:
            coro = self._coroutine()
            if self._sync:
                return self._finish_now(coro)
            context = self._context
            if context is None:
                coro.close()
                raise LogicError(f"coroutine action '{self.full_path}' is not part of a tree")
            run = _Run(self)
            try:
                self._start(context, run, coro)
            except BaseException:
                coro.close()
                raise
            self._run = run
            self._quiet = self._may_be_quiet()
            return RUNNING
        if not run.done:
            self._quiet = self._may_be_quiet()
            return RUNNING
        self._run = None
        if run.error is not None:
            raise run.error
        return run.result

    def _finish_now(self, coro: Coroutine[Any, Any, object]) -> NodeStatus:
        try:
            coro.send(None)
        except StopIteration as stop:
            return self._result(stop.value)
        coro.close()
        raise AssertionError(
            f"coroutine action '{self.full_path}' suspended although its code has no await: "
            "this is a bug in aiobt, please report it"
        )

    def _result(self, value: object) -> NodeStatus:
        if value is True or value is None:
            return SUCCESS
        if value is False:
            return FAILURE
        status = to_status(value, self)
        if status is RUNNING or status is IDLE:
            raise LogicError(
                f"coroutine action '{self.full_path}' returned {status.name}: while its task "
                "is pending the node is RUNNING, so it must finish with SUCCESS or FAILURE"
            )
        return status

    def _start(self, context: TreeContext, run: _Run, coro: Coroutine[Any, Any, object]) -> None:
        loop = context.loop
        if loop is not None:
            # asyncio: the coroutine is the task; its end is seen in a done callback.
            task = loop.create_task(coro, name=f"aiobt action {self.full_path!r}")
            run.task = task
            context.native_tasks.add(task)
            task.add_done_callback(lambda done: self._task_done(run, done))
        else:
            run.scope = anyio.CancelScope()
            context.spawn(self._drive, run, coro)

    def _task_done(self, run: _Run, task: asyncio.Task[object]) -> None:
        context = self._context
        if context is not None:
            context.native_tasks.discard(task)
        try:
            value = task.result()
        except asyncio.CancelledError:
            pass  # halted: nothing to report
        except Exception as exc:
            run.error = exc
        else:
            try:
                run.result = self._result(value)
            except Exception as exc:
                run.error = exc
        # BaseExceptions (KeyboardInterrupt, SystemExit) were re-raised by asyncio itself.
        self._finished(run)

    async def _drive(self, run: _Run, coro: Coroutine[Any, Any, object]) -> None:
        """The task of a run on backends other than asyncio."""
        scope = run.scope
        assert scope is not None
        try:
            if scope.cancel_called:  # halted before the task even started
                coro.close()
                return
            with scope:
                try:
                    value = await coro
                    run.result = self._result(value)
                except Exception as exc:
                    run.error = exc
        finally:
            self._finished(run)

    def _finished(self, run: _Run) -> None:
        run.mark_done()
        if self._run is run:
            self._wake()
            context = self._context
            if context is not None:
                context.emit_wake_up()

    def halt(self) -> None:
        self._quiet = False
        run = self._run
        if run is not None:
            self._run = None
            if not run.done:
                run.cancel()
                context = self._context
                if context is not None:
                    context.pending.append(run)
        self.reset_status()
