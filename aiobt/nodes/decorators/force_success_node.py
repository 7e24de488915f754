"""ForceSuccessNode: the ``ForceSuccess`` decorator (BT.CPP decorators/force_success_node.h)."""

from __future__ import annotations

__all__ = ("ForceSuccessNode",)

from typing import ClassVar

from ...status import NodeStatus
from ._mapping import MappingDecorator


class ForceSuccessNode(MappingDecorator):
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

    _on_success: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _on_failure: ClassVar[NodeStatus] = NodeStatus.SUCCESS
