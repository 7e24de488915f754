"""AlwaysFailureNode: the ``AlwaysFailure`` action (BT.CPP actions/always_failure_node.h)."""

from __future__ import annotations

__all__ = ("AlwaysFailureNode",)

from typing import ClassVar

from ...ports import PortsList
from ...status import NodeStatus
from ..leaf import SyncActionNode

FAILURE = NodeStatus.FAILURE


class AlwaysFailureNode(SyncActionNode):
    """Returns FAILURE, every time it is ticked.

    - tick -> FAILURE (observers see IDLE -> FAILURE).

    Example::

        <Sequence>
            <Action ID="Log"/>
            <AlwaysFailure/>
        </Sequence>

    Ports: none.

    Halt: resets the status only; the node holds no state.
    """

    ports: ClassVar[PortsList] = ()

    def tick(self) -> NodeStatus:
        return FAILURE
