"""KeepRunningUntilFailureNode: the ``KeepRunningUntilFailure`` decorator
(BT.CPP decorators/keep_running_until_failure_node.h)."""

from __future__ import annotations

__all__ = ("KeepRunningUntilFailureNode",)

from ...status import NodeStatus
from ..decorator_node import DecoratorNode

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

    def tick(self) -> NodeStatus:
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        result = self.child.execute_tick()
        if result is FAILURE:
            self.reset_child()
            return FAILURE
        if result is SUCCESS:
            self.reset_child()
        return RUNNING
