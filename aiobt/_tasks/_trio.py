"""Coroutine actions on trio (and any backend other than asyncio): task-group tasks.

Each action is a task of the tree's task group. Trio cannot start a task eagerly, so the
tick that starts an action waits for the task's first step (``ActionTasks.wait_started``)
before it goes on.

On trio the task is started in the group's nursery itself and its scope is trio's own:
anyio's ``start_soon`` adds a task handle, a cancel scope and an event per task, and its
scopes wrap trio's; neither is needed by a task that keeps its result on its run.
"""

from __future__ import annotations

__all__ = ("TrioActionTasks",)

from collections.abc import Callable, Coroutine
from typing import Any

import anyio
import anyio.abc
import sniffio

from ._base import ActionRun, ActionTasks
from ._body import action_body


class TrioActionTasks(ActionTasks):
    def __init__(self, task_group: anyio.abc.TaskGroup) -> None:
        super().__init__()
        nursery = getattr(task_group, "_nursery", None)
        if sniffio.current_async_library() == "trio" and nursery is not None:
            import trio

            self._start_soon: Callable[..., object] = nursery.start_soon
            self._new_scope: Callable[[], Any] = trio.CancelScope
            self._trio_scopes = True
        else:  # pragma: no cover - another backend, another anyio
            self._start_soon = task_group.start_soon
            self._new_scope = anyio.CancelScope
            self._trio_scopes = False

    def cancel(self, run: ActionRun) -> None:
        scope = run.scope
        if scope is None:
            return
        if self._trio_scopes:
            trio_scope: Any = scope  # a trio.CancelScope (see __init__)
            if trio_scope.cancel_called:
                return
            # Trio keeps the first reason a scope learns: one inside a scope cancelled before
            # the halt (the caller's deadline) took that scope's reason, and the task would
            # never see the halt's. A task the tree gives up on is recognised by the halt's
            # reason (``_body._is_halt``): without it, its coroutine is never closed and the
            # scope's exit waits for it for ever.
            trio_scope._cancel_reason = None
        scope.cancel(run.cancel_reason)

    def start(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        self._track(run)
        try:
            self._start_soon(action_body, run, coro, self._new_scope, name=run.name)
        except BaseException:
            self.live.discard(run)
            coro.close()
            raise
