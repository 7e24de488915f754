"""ForceFailureNode: the ``ForceFailure`` decorator (BT.CPP decorators/force_failure_node.h)."""

from __future__ import annotations

__all__ = ("ForceFailureNode",)

from ...status import NodeStatus
from ..decorator_node import DecoratorNode

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class ForceFailureNode(DecoratorNode):
    """Turns a completed child into FAILURE.

    - child SUCCESS or FAILURE -> the child is reset, FAILURE;
    - child RUNNING -> RUNNING;
    - child SKIPPED -> SKIPPED.

    The node is RUNNING while its child ticks (observers see IDLE -> RUNNING -> result).

    Example::

        <ForceFailure>
            <Action ID="LogAttempt"/>
        </ForceFailure>

    Ports: none.

    Halt: halts the child if it is RUNNING and resets it.
    """

    def tick(self) -> NodeStatus:
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        result = self.child.execute_tick()
        if result is SUCCESS or result is FAILURE:
            self.reset_child()
            return FAILURE
        return result
