"""InverterNode: the ``Inverter`` decorator (BT.CPP src/decorators/inverter_node.cpp)."""

from __future__ import annotations

__all__ = ("InverterNode",)

from typing import ClassVar

from ...errors import LogicError
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import TreeNode

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


class InverterNode(DecoratorNode):
    """Swaps SUCCESS and FAILURE of its child.

    - child SUCCESS -> the child is reset, FAILURE;
    - child FAILURE -> the child is reset, SUCCESS;
    - child RUNNING -> RUNNING;
    - child SKIPPED -> SKIPPED;
    - child IDLE -> error "[NAME]: A children should not return IDLE".

    The node is RUNNING while its child ticks (observers see IDLE -> RUNNING -> result).

    Example::

        <Inverter>
            <Condition ID="IsDoorOpen"/>
        </Inverter>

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
        if result is SUCCESS:
            child.reset_status()  # completed: nothing to halt
            return FAILURE
        if result is FAILURE:
            child.reset_status()  # completed: nothing to halt
            return SUCCESS
        if result is RUNNING or result is SKIPPED:
            return result
        raise LogicError(f"[{self.name}]: A children should not return IDLE")

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
