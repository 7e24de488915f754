"""Registrations made from a document's ``<TreeNodesModel>``, for checking trees without the
user's node code (``aiobt validate`` without ``--nodes``).

Each entry becomes a node of its kind with the ports the model declares (any type, as BT.CPP's
``AnyTypeAllowed``); ticking one is refused, since the real code is not there.
"""

from __future__ import annotations

__all__ = ("ModelActionNode", "register_models")

from collections.abc import Iterable
from typing import TYPE_CHECKING, Final

from ..errors import LogicError
from ..nodes.control_node import ControlNode
from ..nodes.decorator_node import DecoratorNode
from ..nodes.leaf import ConditionNode, SyncActionNode
from ..nodes.tree_node import TreeNode
from ..ports import (
    NO_DEFAULT,
    PortInfo,
    bidirectional_port,
    input_port,
    is_valid_port_name,
    output_port,
)
from ..status import NodeStatus
from ..xml.model import Document, NodeModel, PortModel

if TYPE_CHECKING:
    from ..factory import BehaviorTreeFactory


def _refuse(node: TreeNode) -> NodeStatus:
    raise LogicError(
        f"node '{node.full_path}' [{node.registration_id}] comes from a <TreeNodesModel> "
        "entry: it has no code to run (pass the module that registers it)"
    )


class ModelActionNode(SyncActionNode):
    """An action known only from a ``<TreeNodesModel>`` entry."""

    def tick(self) -> NodeStatus:
        return _refuse(self)


class ModelConditionNode(ConditionNode):
    """A condition known only from a ``<TreeNodesModel>`` entry."""

    def tick(self) -> NodeStatus:
        return _refuse(self)


class ModelControlNode(ControlNode):
    """A control node known only from a ``<TreeNodesModel>`` entry."""

    def tick(self) -> NodeStatus:
        return _refuse(self)


class ModelDecoratorNode(DecoratorNode):
    """A decorator known only from a ``<TreeNodesModel>`` entry."""

    def tick(self) -> NodeStatus:
        return _refuse(self)


_CLASSES: Final[dict[str, type[TreeNode]]] = {
    "Action": ModelActionNode,
    "Condition": ModelConditionNode,
    "Control": ModelControlNode,
    "Decorator": ModelDecoratorNode,
}


def _port(model: PortModel) -> PortInfo | None:
    if not is_valid_port_name(model.name):
        return None
    default: object = NO_DEFAULT if model.default is None else model.default
    description = model.description or ""
    if model.direction == "input":
        return input_port(model.name, None, default, description)
    if model.direction == "inout":
        return bidirectional_port(model.name, None, default, description)
    # An output port's default may only name an entry; anything else is dropped.
    if model.default is not None and not model.default.strip().startswith("{"):
        default = NO_DEFAULT
    return output_port(model.name, None, default, description)


def _ports(entry: NodeModel) -> list[PortInfo]:
    ports: dict[str, PortInfo] = {}
    for model in entry.ports:
        info = _port(model)
        if info is not None:
            ports[info.name] = info
    return list(ports.values())


def register_models(factory: BehaviorTreeFactory, documents: Iterable[Document]) -> list[str]:
    """Register every model entry whose ID the factory does not know yet.

    Returns:
        The IDs registered, in document order.
    """
    added: list[str] = []
    for document in documents:
        for entry in document.node_models:
            node_class = _CLASSES.get(entry.kind)
            if node_class is None or factory.registration(entry.node_id) is not None:
                continue
            factory.register_node_type(entry.node_id, node_class, _ports(entry))
            added.append(entry.node_id)
    return added
