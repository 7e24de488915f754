"""Built-in conditions nodes; `NODES` maps each XML ID to its class."""

from __future__ import annotations

__all__ = ("NODES", "ScriptCondition")

from ..tree_node import TreeNode
from .script_condition import ScriptCondition as ScriptCondition

NODES: dict[str, type[TreeNode]] = {
    "ScriptCondition": ScriptCondition,
}
