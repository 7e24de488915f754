"""SubTreeNode: what an XML ``<SubTree ID="X"/>`` becomes
(BT.CPP src/decorators/subtree_node.cpp)."""

from __future__ import annotations

__all__ = ("SubTreeNode",)

from typing import ClassVar

from ...ports import PortsList
from ...status import NodeStatus, NodeType
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class SubTreeNode(DecoratorNode):
    """Runs the root of another ``<BehaviorTree>`` in a child blackboard scope.

    - child RUNNING / SUCCESS / FAILURE / SKIPPED -> returned as is (a completed child is
      reset, as for every decorator).

    Example::

        <SubTree ID="MoveRobot" target="{move_goal}" _autoremap="false"/>

    Attributes other than ``ID``, ``name``, ``_autoremap`` and the pre/post conditions map
    the subtree's keys: ``P="{K}"`` remaps ``P`` inside to ``K`` outside, ``P="{=}"`` is
    ``P="{P}"``, ``P="literal"`` sets ``P`` in the subtree's own blackboard.
    ``_autoremap="true"`` lets every non-private key (not starting with ``_``) fall through
    to the parent.

    Ports: ``_autoremap`` (bool, default false).

    Halt: halts the subtree's root if it is RUNNING and resets it.
    """

    node_type: ClassVar[NodeType] = NodeType.SUBTREE
    # `_autoremap` is not a valid port name for users: the builder reads it itself.
    ports: ClassVar[PortsList] = ()
    _forwards_quiet: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig, subtree_id: str = "") -> None:
        super().__init__(name, config)
        #: The ID of the <BehaviorTree> this node instantiates.
        self.subtree_id = subtree_id

    def _quiet_source(self) -> TreeNode | None:
        return self._child

    def tick(self) -> NodeStatus:
        if self.status is IDLE:
            self.set_status(RUNNING)
        child = self.child
        result = child.execute_tick()
        if result is SUCCESS or result is FAILURE:
            # Reset before this node's own status changes: observers see the subtree's root
            # go back to IDLE first, as in BT.CPP.
            child.reset_status()
        return result
