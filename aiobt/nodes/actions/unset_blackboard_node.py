"""UnsetBlackboardNode: the ``UnsetBlackboard`` action (BT.CPP actions/unset_blackboard_node.h)."""

from __future__ import annotations

__all__ = ("UnsetBlackboardNode",)

from typing import ClassVar, Final

from ...errors import BlackboardError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..leaf import SyncActionNode

SUCCESS = NodeStatus.SUCCESS

KEY: Final = "key"


class UnsetBlackboardNode(SyncActionNode):
    """Removes an entry from the node's own blackboard, then returns SUCCESS.

    - the entry exists in this blackboard -> removed -> SUCCESS;
    - it does not exist -> nothing happens -> SUCCESS;
    - only the local storage is touched (no SubTree remapping, no ``@``), like
      ``Blackboard.unset()``: inside a SubTree, a remapped key is left alone in the parent;
    - no ``key`` -> error "missing input port [key]" when ticked.

    Example::

        <UnsetBlackboard key="target_pose"/>

    Ports:
        key (str, required): the name of the entry to remove.

    Halt: resets the status only; the node holds no state.
    """

    ports: ClassVar[PortsList] = (input_port(KEY, str, description="Key of the entry to remove"),)

    def tick(self) -> NodeStatus:
        try:
            key = self.get_input(KEY)
        except BlackboardError as exc:
            raise BlackboardError(f"missing input port [{KEY}] ({exc})", KEY) from None
        self.config.blackboard.unset(key)
        return SUCCESS
