"""InverterNode: the ``Inverter`` decorator (BT.CPP src/decorators/inverter_node.cpp)."""

from __future__ import annotations

__all__ = ("InverterNode",)

from typing import ClassVar

from ...status import NodeStatus
from ._mapping import MappingDecorator


class InverterNode(MappingDecorator):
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

    _on_success: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _on_failure: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _refuses_idle_child: ClassVar[bool] = True
