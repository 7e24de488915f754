"""The life of a coroutine action's task, in one place: start, cancel, await the cleanup,
reap, abandon.

``ActionTasks`` is the interface the tree uses; ``_asyncio.py`` and ``_trio.py`` implement
it (the layout of anyio's ``_backends/``). Every backend runs the action's coroutine through
the same task body (``_body.py``): its own anyio cancel scope (so a halt is a scope
cancellation, and the action's own shields are respected on both backends), its result or
error kept on an ``ActionRun``, and a trampoline that sees the coroutine's first suspension
and can close a coroutine that keeps ignoring its cancellation.

Nodes never see tasks: ``CoroActionNode`` holds an ``ActionRun`` and asks the tree's context.
"""

from __future__ import annotations

__all__ = ("ActionRun", "ActionTasks", "create_action_tasks")

import anyio.abc
import sniffio

from ._base import ActionRun, ActionTasks


def create_action_tasks(task_group: anyio.abc.TaskGroup) -> ActionTasks:
    """The implementation for the backend running now (call inside the tree's scope)."""
    if sniffio.current_async_library() == "asyncio":
        from ._asyncio import AsyncioActionTasks

        return AsyncioActionTasks()
    from ._trio import TrioActionTasks

    return TrioActionTasks(task_group)
