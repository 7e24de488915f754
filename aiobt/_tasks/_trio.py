"""Coroutine actions on trio (and any backend other than asyncio): task-group tasks.

Each action is a task of the tree's task group. Trio cannot start a task eagerly, so the
tick that starts an action waits for the task's first step (``ActionTasks.wait_started``)
before it goes on.
"""

from __future__ import annotations

__all__ = ("TrioActionTasks",)

from collections.abc import Coroutine
from typing import Any

import anyio.abc

from ._base import ActionRun, ActionTasks
from ._body import action_body


class TrioActionTasks(ActionTasks):
    def __init__(self, task_group: anyio.abc.TaskGroup) -> None:
        super().__init__()
        self._group = task_group

    def start(self, run: ActionRun, coro: Coroutine[Any, Any, object]) -> None:
        self._track(run)
        try:
            self._group.start_soon(action_body, run, coro, name=run.name)
        except BaseException:
            self.live.discard(run)
            coro.close()
            raise
