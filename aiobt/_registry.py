"""What the tree builder reads of a factory: registrations, tree definitions, enums,
substitution rules (the small interface between ``aiobt.factory`` and ``aiobt.xml.builder``,
so that neither reads the other's private attributes)."""

from __future__ import annotations

__all__ = ("NodeBuilder", "NodeManifest", "NodeRegistration", "Registry")

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from .ports import PortInfo
from .status import NodeType

if TYPE_CHECKING:
    from .nodes.tree_node import NodeConfig, TreeNode
    from .substitution import SubstitutionRule
    from .xml.model import PortModel, TreeDefinition

NodeBuilder = Callable[[str, "NodeConfig"], "TreeNode"]


@dataclass(frozen=True)
class NodeManifest:
    """What the loader knows of a registered node type."""

    registration_id: str
    node_type: NodeType
    ports: tuple[PortInfo, ...]
    description: str = ""

    def port(self, name: str) -> PortInfo | None:
        for info in self.ports:
            if info.name == name:
                return info
        return None


@dataclass(frozen=True)
class NodeRegistration:
    """A registered ID: its manifest and how to build an instance.

    Attributes:
        plain: ``builder(name, config)`` does nothing but call ``node_class``'s constructor
            (with arguments fixed at registration): the factory made it, the user did not
            (``register_builder``). A tree plan may then replay what that constructor does
            instead of calling it, when the constructor is aiobt's own (see
            :func:`aiobt.xml.plan.node_template`).
    """

    manifest: NodeManifest
    builder: NodeBuilder
    node_class: type[TreeNode]
    builtin: bool = False
    plain: bool = False


class Registry(Protocol):
    """What building a tree reads (``BehaviorTreeFactory`` implements it)."""

    @property
    def halt_timeout(self) -> float: ...

    @property
    def scripting_enums(self) -> Mapping[str, int]: ...

    @property
    def substitution_rules(self) -> Mapping[str, SubstitutionRule]: ...

    def registration(self, registration_id: str) -> NodeRegistration | None: ...

    def registrations(self) -> dict[str, NodeRegistration]: ...

    def registered_ids(self) -> list[str]: ...

    def tree_definition(self, tree_id: str) -> TreeDefinition | None: ...

    def registered_behavior_trees(self) -> list[str]: ...

    def subtree_ports(self, tree_id: str) -> Mapping[str, PortModel]: ...
