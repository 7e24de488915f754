"""The table of built-in node IDs the factory registers (BT.CPP src/bt_factory.cpp)."""

from __future__ import annotations

__all__ = ("BUILTIN_NODES", "REQUIRED_PORTS")

from ..ports import PortDirection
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


def _required_ports(node_class: type[TreeNode]) -> tuple[str, ...]:
    """The input ports without a default: BT.CPP fails every tick of a node missing one
    ("Missing parameter [num_attempts] in RetryNode"). Switch is the exception: its
    ``variable`` and ``case_N`` may be missing (they then match nothing)."""
    if node_class.__name__.startswith("Switch"):
        return ()
    return tuple(
        port.name
        for port in node_class.provided_ports()
        if port.direction is not PortDirection.OUTPUT and not port.has_default
    )


#: Built-in ID -> the ports its XML element must set: a missing one is a load error
#: (the builder's check), not an error on every tick as in BT.CPP.
REQUIRED_PORTS: dict[str, tuple[str, ...]] = {
    registration_id: required
    for registration_id, node_class in BUILTIN_NODES.items()
    if (required := _required_ports(node_class))
}
