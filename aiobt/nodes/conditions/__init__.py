"""Built-in conditions nodes; `NODES` maps each XML ID to its class."""

from __future__ import annotations

__all__ = ("NODES",)

from ..tree_node import TreeNode

NODES: dict[str, type[TreeNode]] = {}
