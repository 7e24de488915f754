"""ForceFailureNode: the ``ForceFailure`` decorator (BT.CPP decorators/force_failure_node.h)."""

from __future__ import annotations

__all__ = ("ForceFailureNode",)

from typing import ClassVar

from ...status import NodeStatus
from ._mapping import MappingDecorator


class ForceFailureNode(MappingDecorator):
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

    _on_success: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _on_failure: ClassVar[NodeStatus] = NodeStatus.FAILURE
