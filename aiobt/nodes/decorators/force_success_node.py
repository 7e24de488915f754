"""ForceSuccessNode: the ``ForceSuccess`` decorator (BT.CPP decorators/force_success_node.h)."""

from __future__ import annotations

__all__ = ("ForceSuccessNode",)

from typing import ClassVar

from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import TreeNode

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class ForceSuccessNode(DecoratorNode):
    """Turns a completed child into SUCCESS.

    - child SUCCESS or FAILURE -> the child is reset, SUCCESS;
    - child RUNNING -> RUNNING;
    - child SKIPPED -> SKIPPED.

    The node is RUNNING while its child ticks (observers see IDLE -> RUNNING -> result).

    Example::

        <ForceSuccess>
            <Action ID="TryToCharge"/>
        </ForceSuccess>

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
        if result is SUCCESS or result is FAILURE:
            child.reset_status()  # completed: nothing to halt
            return SUCCESS
        return result

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
