"""The table of built-in node IDs the factory registers (BT.CPP src/bt_factory.cpp)."""

from __future__ import annotations

__all__ = ("BUILTIN_NODES",)

from .actions import NODES as _ACTIONS
from .conditions import NODES as _CONDITIONS
from .controls import NODES as _CONTROLS
from .decorators import NODES as _DECORATORS
from .decorators.subtree_node import SubTreeNode
from .tree_node import TreeNode

BUILTIN_NODES: dict[str, type[TreeNode]] = {
    **_CONTROLS,
    **_DECORATORS,
    "SubTree": SubTreeNode,
    **_ACTIONS,
    **_CONDITIONS,
}
