"""AlwaysSuccessNode: the ``AlwaysSuccess`` action (BT.CPP actions/always_success_node.h)."""

from __future__ import annotations

__all__ = ("AlwaysSuccessNode",)

from typing import ClassVar

from ...ports import PortsList
from ...status import NodeStatus
from ..leaf import SyncActionNode

SUCCESS = NodeStatus.SUCCESS


class AlwaysSuccessNode(SyncActionNode):
    """Returns SUCCESS, every time it is ticked.

    - tick -> SUCCESS (observers see IDLE -> SUCCESS).

    Example::

        <Fallback>
            <Condition ID="IsDoorOpen"/>
            <AlwaysSuccess/>
        </Fallback>

    Ports: none.

    Halt: resets the status only; the node holds no state.
    """

    ports: ClassVar[PortsList] = ()

    def tick(self) -> NodeStatus:
        return SUCCESS
