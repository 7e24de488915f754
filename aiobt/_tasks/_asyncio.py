"""Coroutine actions on asyncio: plain tasks, started eagerly.

An action's task is a plain ``asyncio.Task`` (a third of the cost of a task-group task),
tracked in ``ActionTasks.live`` and reaped when the tree's scope closes.

Its first step runs inside the tick that starts it, so an action that finishes without
suspending finishes in that tick, and one that is RUNNING has begun. Python 3.12+ starts the
task eagerly itself; on 3.11 the same is done here: the task is created, made the loop's
current task while the body takes its first step, and handed the rest through ``_Resume``.
On 3.10, whose tasks cannot take an outside context, the tick waits for the first step
instead (a trip through the loop).
"""

from __future__ import annotations

__all__ = ("AsyncioActionTasks",)

import asyncio
import collections.abc
import contextvars
import sys
from collections.abc import Coroutine, Generator
from typing import Any

from ._base import ActionRun, ActionTasks
from ._body import action_body


class AsyncioActionTasks(ActionTasks):
    def __init__(self) -> None:
        super().__init__()
        self._loop = asyncio.get_running_loop()

    def start(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        self._track(run)
        body = action_body(run, coro)
        if sys.version_info >= (3, 12):
            run.task = asyncio.Task(body, loop=self._loop, name=run.name, eager_start=True)
        elif sys.version_info >= (3, 11):
            run.task = _start_eagerly(self._loop, body, run.name)
        else:
            run.task = self._loop.create_task(body, name=run.name)


if sys.version_info < (3, 12):  # pragma: no cover - exercised on 3.10 and 3.11 only

    def _start_eagerly(
        loop: asyncio.AbstractEventLoop, body: Coroutine[Any, Any, None], name: str
    ) -> asyncio.Task[None]:
        """What ``eager_start=True`` does on 3.12: the body's first step, now."""
        from asyncio.tasks import _enter_task, _leave_task

        context = contextvars.copy_context()
        resume = _Resume(body)
        task = loop.create_task(resume, name=name, context=context)  # type: ignore[call-arg]
        current = asyncio.current_task(loop)
        if current is not None:
            _leave_task(loop, current)
        _enter_task(loop, task)
        try:
            context.run(resume.first_step)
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
