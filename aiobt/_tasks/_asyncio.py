"""Coroutine actions on asyncio: plain tasks, started eagerly.

An action's task is a plain ``asyncio.Task`` (a third of the cost of a task-group task),
tracked in ``ActionTasks.live`` and reaped when the tree's scope closes.

Its first step runs inside the tick that starts it, so an action that finishes without
suspending finishes in that tick, and one that is RUNNING has begun. Python 3.12+ starts the
task eagerly itself; on 3.11 the same is done here: the task is created, made the loop's
current task while the body takes its first step, and handed the rest through ``_Resume``.
On 3.10, whose tasks cannot take an outside context, the tick waits for the first step
instead (a trip through the loop).

The run's cancel scope is made by its halt, not entered by the task: entering and leaving
an anyio scope costs more than the task itself, and most actions are never halted. The halt
puts the new scope at the root of the task's anyio scopes, where one entered first thing
in the task would be (``_root_scope``), then cancels it: the action sees exactly what an
entered scope would give it (anyio's level cancellation, its own shields honoured). That
uses anyio's asyncio internals, checked at import; without them the task enters its scope
itself (``action_body``), as on trio.
"""

from __future__ import annotations

__all__ = ("AsyncioActionTasks",)

import asyncio
import collections.abc
import contextvars
import functools
import importlib
import sys
from collections.abc import Coroutine, Generator
from typing import Any

import anyio

from ._base import ActionRun, ActionTasks
from ._body import ScopelessBody, action_body


def _anyio_internals() -> Any:
    """anyio's asyncio backend module, if it has what ``_root_scope`` relies on; else None."""
    try:
        module = importlib.import_module("anyio._backends._asyncio")
        scope = module.CancelScope()
        state = module.TaskState(None, scope)
        states = module._task_states
    except (ImportError, AttributeError, TypeError):  # pragma: no cover - another anyio
        return None
    needed = (
        "_host_task",
        "_tasks",
        "_child_scopes",
        "_parent_scope",
        "_cancel_called",
        "_cancel_reason",
        "_deliver_cancellation",
    )
    if all(hasattr(scope, name) for name in needed) and hasattr(state, "cancel_scope"):
        return module if hasattr(states, "get") else None
    return None  # pragma: no cover


_ANYIO_ASYNCIO: Any = _anyio_internals()
#: Whether halts create the run's scope (see the module doc); tests turn it off to run the
#: other way.
LAZY_SCOPES = _ANYIO_ASYNCIO is not None


class AsyncioActionTasks(ActionTasks):
    def __init__(self) -> None:
        super().__init__()
        self._loop = asyncio.get_running_loop()
        self._lazy = LAZY_SCOPES

    def start(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        self._track(run)
        body = ScopelessBody(run, coro) if self._lazy else action_body(run, coro)
        if sys.version_info >= (3, 12):
            run.task = asyncio.Task(body, loop=self._loop, name=run.name, eager_start=True)
        elif sys.version_info >= (3, 11):
            run.task = _start_eagerly(self._loop, body, run.name)
        else:
            run.task = self._loop.create_task(body, name=run.name)

    def cancel(self, run: ActionRun) -> None:
        if not self._lazy:
            super().cancel(run)
            return
        task = run.task
        # A task that has not taken its first step (3.10) sees ``run.halted`` when it does.
        if run.started and isinstance(task, asyncio.Task) and not task.done():
            if run.scope is None:
                scope = run.scope = _root_scope(task)
                run.add_waiter(functools.partial(_release_root_scope, task, scope))
                _cancel_quietly(scope, run.cancel_reason)
            else:
                run.scope.cancel(run.cancel_reason)


def _root_scope(task: asyncio.Task[Any]) -> anyio.CancelScope:
    """A new anyio scope, made the outermost of ``task``'s as if the task had entered it
    first thing: the scopes the task has entered (and enters from now on) are inside it,
    and cancelling it cancels the task through them."""
    scope: Any = _ANYIO_ASYNCIO.CancelScope()  # anyio's asyncio class, internals and all
    scope._host_task = task  # cancel() delivers to a scope's host task
    states = _ANYIO_ASYNCIO._task_states
    state = states.get(task)
    if state is None:
        states[task] = _ANYIO_ASYNCIO.TaskState(None, scope)
        scope._tasks.add(task)
    elif state.cancel_scope is None:
        state.cancel_scope = scope
        scope._tasks.add(task)
    else:  # inside scopes of its own: ours goes around the outermost one
        outermost = state.cancel_scope
        while outermost._parent_scope is not None:
            outermost = outermost._parent_scope
        outermost._parent_scope = scope
        scope._child_scopes.add(outermost)
    result: anyio.CancelScope = scope
    return result


def _release_root_scope(task: asyncio.Task[Any], scope: Any) -> None:
    """Once the task has ended: the scope ``_root_scope`` made lets go of it, as an anyio
    scope does on exit (this one is never entered). Kept, its links would keep the task,
    and the action's tree through it, alive for ever: anyio's task states (weakly keyed by
    the task) hold the scope."""
    scope._host_task = None
    scope._tasks.discard(task)
    state = _ANYIO_ASYNCIO._task_states.get(task)
    if state is not None and state.cancel_scope is scope:
        state.cancel_scope = None


def _cancel_quietly(scope: Any, reason: str) -> None:
    """``scope.cancel(reason)`` for a new scope (no deadline, never cancelled), without
    the repr of the halting task that anyio puts in the message (most of a halt's cost
    when thousands of actions are halted together). anyio knows its cancellation by the
    message's start; the halt knows its own by the end."""
    scope._cancel_called = True
    scope._cancel_reason = f"Cancelled via cancel scope {id(scope):x}; reason: {reason}"
    scope._deliver_cancellation(scope)


if sys.version_info < (3, 12):  # pragma: no cover - exercised on 3.10 and 3.11 only

    def _start_eagerly(
        loop: asyncio.AbstractEventLoop,
        body: ScopelessBody | Coroutine[Any, Any, None],
        name: str,
    ) -> asyncio.Task[None]:
        """What ``eager_start=True`` does on 3.12: the body's first step, now."""
        from asyncio.tasks import _enter_task, _leave_task

        context = contextvars.copy_context()
        stepped = body if isinstance(body, ScopelessBody) else _Resume(body)
        task = loop.create_task(stepped, name=name, context=context)  # type: ignore[call-arg]
        current = asyncio.current_task(loop)
        if current is not None:
            _leave_task(loop, current)
        _enter_task(loop, task)
        try:
            context.run(stepped.first_step)
        finally:
            _leave_task(loop, task)
            if current is not None:
                _enter_task(loop, current)
        return task

    class _Resume(collections.abc.Coroutine):  # type: ignore[type-arg]
        """The task's coroutine on 3.11: it hands the task what the body's first step
        yielded, then forwards every step to the body. Unlike a coroutine function, it
        forwards a cancellation that arrives before the task's first step to the body
        (whose first step already ran)."""

        __slots__ = ("_body", "_ended", "_error", "_first", "_stepped")

        def __init__(self, body: Coroutine[Any, Any, None]) -> None:
            self._body = body
            self._first: object = None
            self._error: BaseException | None = None
            self._stepped = False
            self._ended = False

        def first_step(self) -> None:
            try:
                self._first = self._body.send(None)
            except StopIteration:
                self._ended = True
            except BaseException as exc:  # the task raises it when it first runs
                self._ended = True
                self._error = exc

        def send(self, value: object) -> object:
            if not self._stepped:
                self._stepped = True
                if self._ended:
                    error, self._error = self._error, None
                    if error is not None:
                        raise error
                    raise StopIteration
                return self._first
            return self._body.send(value)

        def throw(self, *args: Any) -> object:
            self._stepped = True
            if self._ended:
                raise args[0] if len(args) == 1 else args[1]
            return self._body.throw(*args)

        def close(self) -> None:
            self._body.close()

        def __await__(self) -> Generator[Any, Any, None]:
            raise TypeError("_Resume is driven by its task only")
