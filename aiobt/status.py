"""Node statuses and node kinds (BT.CPP include/behaviortree_cpp/basic_types.h)."""

from __future__ import annotations

__all__ = ("NodeStatus", "NodeType", "is_active", "is_completed")

from enum import Enum, IntEnum


class NodeStatus(IntEnum):
    """The result of a tick, and the status a node keeps between ticks."""

    #: Not started, or reset by its parent. Only the framework puts a node back into IDLE.
    IDLE = 0
    #: Started and not finished: a coroutine action whose task is pending, a running control.
    RUNNING = 1
    #: Finished successfully.
    SUCCESS = 2
    #: Finished unsuccessfully.
    FAILURE = 3
    #: "I was not executed" (a pre-condition skipped the node). Returned to the parent but
    #: never stored as the node's own status; observers see ``IDLE -> SKIPPED -> IDLE``.
    SKIPPED = 4

    def __str__(self) -> str:
        return self.name


class NodeType(Enum):
    """The family of a node, as in the explicit XML syntax (`<Action ID="...">`)."""

    UNDEFINED = "Undefined"
    ACTION = "Action"
    CONDITION = "Condition"
    CONTROL = "Control"
    DECORATOR = "Decorator"
    SUBTREE = "SubTree"


def is_active(status: NodeStatus) -> bool:
    """True for RUNNING, SUCCESS and FAILURE (neither IDLE nor SKIPPED)."""
    return status is not NodeStatus.IDLE and status is not NodeStatus.SKIPPED


def is_completed(status: NodeStatus) -> bool:
    """True for SUCCESS and FAILURE."""
    return status is NodeStatus.SUCCESS or status is NodeStatus.FAILURE
