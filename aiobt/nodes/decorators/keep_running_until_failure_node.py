"""KeepRunningUntilFailureNode: the ``KeepRunningUntilFailure`` decorator
(BT.CPP decorators/keep_running_until_failure_node.h)."""

from __future__ import annotations

__all__ = ("KeepRunningUntilFailureNode",)

from typing import ClassVar

from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import TreeNode

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class KeepRunningUntilFailureNode(DecoratorNode):
    """Ticks its child again and again until it fails.

    - child FAILURE -> the child is reset, FAILURE;
    - child SUCCESS -> the child is reset, RUNNING (no wake-up: the child runs again on the
      next tick, not in this one);
    - child RUNNING -> RUNNING;
    - child SKIPPED -> RUNNING.

    Example::

        <KeepRunningUntilFailure>
            <Condition ID="BatteryOK"/>
        </KeepRunningUntilFailure>

    Ports: none.

    Halt: halts the child if it is RUNNING and resets it.
    """

    #: While RUNNING it only ticks its RUNNING child: quiet when that child is.
    _forwards_quiet: ClassVar[bool] = True

    def tick(self) -> NodeStatus:
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        child = self.child
        result = child.execute_tick()
        if result is FAILURE:
            child.reset_status()  # completed: nothing to halt
            return FAILURE
        if result is SUCCESS:
            child.reset_status()  # completed: nothing to halt
        return RUNNING

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
