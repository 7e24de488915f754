"""Built-in actions nodes; `NODES` maps each XML ID to its class."""

from __future__ import annotations

__all__ = (
    "NODES",
    "AlwaysFailureNode",
    "AlwaysSuccessNode",
    "EntryUpdatedAction",
    "ScriptNode",
    "SetBlackboardNode",
    "SleepNode",
    "UnsetBlackboardNode",
)

from ..tree_node import TreeNode
from .always_failure_node import AlwaysFailureNode as AlwaysFailureNode
from .always_success_node import AlwaysSuccessNode as AlwaysSuccessNode
from .script_node import ScriptNode as ScriptNode
from .set_blackboard_node import SetBlackboardNode as SetBlackboardNode
from .sleep_node import SleepNode as SleepNode
from .unset_blackboard_node import UnsetBlackboardNode as UnsetBlackboardNode
from .updated_action import EntryUpdatedAction as EntryUpdatedAction

NODES: dict[str, type[TreeNode]] = {
    "AlwaysSuccess": AlwaysSuccessNode,
    "AlwaysFailure": AlwaysFailureNode,
    "Script": ScriptNode,
    "SetBlackboard": SetBlackboardNode,
    "UnsetBlackboard": UnsetBlackboardNode,
    "Sleep": SleepNode,
    "WasEntryUpdated": EntryUpdatedAction,
}
