"""Actions that stay RUNNING across ticks: StatefulActionNode (polled callbacks) and
CoroActionNode (an ``async def``: RUNNING while its task is pending).

BT.CPP include/behaviortree_cpp/action_node.h (StatefulActionNode, CoroActionNode).
"""

from __future__ import annotations

__all__ = ("CoroActionNode", "StatefulActionNode")

import math
from collections.abc import Callable, Coroutine
from typing import Any, ClassVar

import anyio

from .._tasks import ActionRun
from .._tasks._base import task_name
from ..errors import ActionCancelledError, LogicError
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
        # A NodeStatus is taken as it is, without a call to to_status (10,000 Sleeps armed in
        # one tick are 10,000 of these).
        if status is IDLE:
            self._halt_requested = False
            result = self.on_start()
            if type(result) is not NodeStatus:
                result = to_status(result, self)
            if result is IDLE:
                raise LogicError("StatefulActionNode::on_start() must not return IDLE")
            return result
        if status is RUNNING:
            result = self.on_running()
            if type(result) is not NodeStatus:
                result = to_status(result, self)
            if result is IDLE:
                raise LogicError("StatefulActionNode::on_running() must not return IDLE")
            return result
        return status

    def halt(self) -> None:
        self._halt_requested = True
        if self.status is RUNNING:
            self.on_halted()
        self.reset_status()


CoroFunction = Callable[[Any], Coroutine[Any, Any, object]]


class CoroActionNode(ActionNodeBase):
    """An ``async def fn(node)`` action: RUNNING while its task is pending.

    - The first tick starts the coroutine in a task of the tree's scope and runs its first
      step before going on: an action that finishes without suspending finishes in that
      tick (whatever its code looks like), and one that returns RUNNING has begun.
    - While the task is pending, ticks return RUNNING. When it ends, the tree is woken at
      once and the next tick returns its result: a NodeStatus, ``True``/``None`` (SUCCESS) or
      ``False`` (FAILURE). An exception is raised from that tick as a ``NodeExecutionError``;
      a ``KeyboardInterrupt`` or ``SystemExit`` halts the tree and is raised as it is.
    - Halting cancels the task's own cancel scope (shields inside the action are honoured);
      the halt waits for the end of its cleanup (``finally``, ``except`` cancellation)
      within the tree's halt timeout, then runs ``_onHalted``, before the tick goes on.

    Subclass and override ``run()``, or register a function with ``register_simple_action``.
    The task itself (start, cancel, reap) is the tree's business (``aiobt/_tasks/``).
    """

    #: Trees holding one tick in the runner, so that halting it can wait for its cleanup.
    _needs_runner: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig, function: CoroFunction | None = None) -> None:
        super().__init__(name, config)
        self._function = function
        self._run: ActionRun | None = None
        #: The name of every task this node starts (made at its first start).
        self._task_name: str | None = None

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
            context = self._context
            if context is None:
                raise LogicError(f"coroutine action '{self.full_path}' is not part of a tree")
            name = self._task_name
            if name is None:
                name = self._task_name = task_name(self)
            run = self._run = ActionRun(self, self._task_ended, name)
            coro = self._coroutine()
            try:
                context.start_action(run, coro)
            except BaseException:
                self._run = None
                raise
            if not run.done:
                self._quiet = self._may_be_quiet()
                return RUNNING
        elif not run.done:
            self._quiet = self._may_be_quiet()
            return RUNNING
        if run.interrupted and _interrupted_by_the_tree_cancellation():
            # The tree's own task is being cancelled too (its caller's scope, the tree's
            # scope): it sees that at its next checkpoint; until then the node has no result.
            self._quiet = False
            return RUNNING
        self._run = None
        self._quiet = False
        if run.fatal is not None:
            raise run.fatal
        if run.error is not None:
            raise run.error
        if run.interrupted:
            raise ActionCancelledError(
                "the action's task was cancelled, and not by the tree (task.cancel() on it, "
                "or a CancelledError it raised or let through from a future cancelled "
                "elsewhere): it has no result (an action that gives up returns False)"
            )
        return self._result(run.value)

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

    def _task_ended(self, run: ActionRun) -> None:
        """In the task, when it ended: wake the tree, unless the tick is waiting for it."""
        if self._run is run and not run.inline:
            self._wake()
            self.emit_wake_up()

    def halt(self) -> None:
        self._quiet = False
        run = self._run
        if run is not None:
            self._run = None
            context = self._context
            if not run.done and context is not None:
                context.halt_action(run)
        self.reset_status()


def _interrupted_by_the_tree_cancellation() -> bool:
    """Whether the task ticking the tree is cancelled (its effective deadline has passed):
    then an action cancelled from outside was cancelled with it, not on its own."""
    return anyio.current_effective_deadline() == -math.inf
