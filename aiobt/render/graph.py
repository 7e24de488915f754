"""The picture's model: a tree of boxes built from the XML model and the registrations, with
node kinds, ports and pre/post conditions; SubTrees expanded in place or collapsed."""

from __future__ import annotations

__all__ = ("DrawNode", "build_graph", "default_tree_id", "walk")

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Final

from ..ports import PortDirection, is_valid_port_name
from ..status import NodeType
from ..xml.builder import CONDITION_ATTRIBUTES
from ..xml.model import Document, NodeElement

if TYPE_CHECKING:
    from ..factory import BehaviorTreeFactory

#: How a port's direction is drawn before its value.
ARROWS: Final = {
    PortDirection.INPUT: "\u2190",  # ←: read from
    PortDirection.OUTPUT: "\u2192",  # →: written to
    PortDirection.INOUT: "\u2194",  # ↔
    None: "=",  # the node is not registered: direction unknown
}


@dataclass(eq=False)
class DrawNode:
    """One box.

    Attributes:
        key: a unique identifier in the picture (``n1``, ``n2``...).
        node_id: the registration ID (``SubTree`` for a SubTree).
        name: the ``name`` attribute, when written.
        kind: the registered node type (``UNDEFINED`` when the ID is not registered).
        ports: ``(port, value, direction)`` as written.
        conditions: ``(attribute, script)`` for each pre/post condition written.
        subtree_id: the tree a SubTree instantiates.
        expanded: a SubTree whose tree is drawn inside it (its only child is that root).
        line: the line of the element.
    """

    key: str
    node_id: str
    name: str | None
    kind: NodeType
    ports: list[tuple[str, str, PortDirection | None]] = field(default_factory=list)
    conditions: list[tuple[str, str]] = field(default_factory=list)
    subtree_id: str | None = None
    expanded: bool = False
    line: int = 0
    children: list[DrawNode] = field(default_factory=list)

    @property
    def title(self) -> str:
        """``SubTree: Dock``, ``OpenDoor``."""
        if self.subtree_id is not None:
            return f"SubTree: {self.subtree_id}"
        return self.node_id

    def detail_lines(self) -> list[str]:
        """The lines under the title: the name, each port, each condition."""
        lines: list[str] = []
        if self.name is not None and self.name != (self.subtree_id or self.node_id):
            lines.append(f'"{self.name}"')
        lines.extend(f"{port} {ARROWS[direction]} {value}" for port, value, direction in self.ports)
        lines.extend(f"{attribute}: {code}" for attribute, code in self.conditions)
        return lines

    def iter_nodes(self) -> Iterator[DrawNode]:
        """This box and every box under it, pre-order (iterative)."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))


_MODEL_DIRECTIONS: Final = {
    "input": PortDirection.INPUT,
    "output": PortDirection.OUTPUT,
    "inout": PortDirection.INOUT,
}


def default_tree_id(document: Document) -> str | None:
    """``main_tree_to_execute``, else the first tree of the document."""
    if document.main_tree_to_execute is not None:
        return document.main_tree_to_execute
    return document.trees[0].tree_id if document.trees else None


class _Builder:
    def __init__(self, document: Document, factory: BehaviorTreeFactory, expand: bool) -> None:
        self.document = document
        self.factory = factory
        self.expand = expand
        self.count = 0

    def box(self, element: NodeElement) -> DrawNode:
        self.count += 1
        registration = self.factory.registration(element.node_id)
        manifest = registration.manifest if registration is not None else None
        if element.is_subtree:
            kind = NodeType.SUBTREE
        else:
            kind = manifest.node_type if manifest is not None else NodeType.UNDEFINED
        node = DrawNode(
            f"n{self.count}",
            element.node_id,
            element.name,
            kind,
            line=element.line,
            subtree_id=element.subtree_id,
        )
        for attribute, value in element.attributes:
            if attribute in CONDITION_ATTRIBUTES:
                node.conditions.append((attribute, value))
            elif is_valid_port_name(attribute):
                info = manifest.port(attribute) if manifest is not None else None
                direction = info.direction if info is not None else None
                if element.is_subtree:
                    model = self.document.subtree_ports(element.subtree_id or "").get(attribute)
                    direction = _MODEL_DIRECTIONS.get(model.direction) if model else None
                node.ports.append((attribute, value, direction))
        return node

    def build(self, tree_id: str) -> DrawNode:
        definition = self.document.tree(tree_id)
        if definition is None:
            raise KeyError(tree_id)
        root = self.box(definition.root)
        # (element, its box, the SubTree chain above it): iterative, any depth.
        stack: list[tuple[NodeElement, DrawNode, tuple[str, ...]]] = [
            (definition.root, root, (tree_id,))
        ]
        while stack:
            element, node, chain = stack.pop()
            if element.is_subtree:
                target = self.document.tree(element.subtree_id or "")
                # A recursive SubTree (an error the loader reports) is drawn collapsed.
                if self.expand and target is not None and target.tree_id not in chain:
                    child = self.box(target.root)
                    node.children.append(child)
                    node.expanded = True
                    stack.append((target.root, child, (*chain, target.tree_id)))
                continue
            pending = []
            for child_element in element.children:
                child = self.box(child_element)
                node.children.append(child)
                pending.append((child_element, child, chain))
            stack.extend(reversed(pending))
        return root


def build_graph(
    document: Document, factory: BehaviorTreeFactory, tree_id: str, *, expand: bool = True
) -> DrawNode:
    """The boxes of tree ``tree_id``.

    Args:
        document: the parsed file.
        factory: gives each ID its kind and its ports' directions (built-ins and whatever
            is registered on it).
        tree_id: the ``<BehaviorTree>`` to draw.
        expand: draw each SubTree's tree inside it (``False``: one box per SubTree).

    Raises:
        KeyError: no tree ``tree_id`` in the document.
    """
    root = _Builder(document, factory, expand).build(tree_id)
    for number, node in enumerate(root.iter_nodes(), 1):  # keys in reading order
        node.key = f"n{number}"
    return root


def walk(root: DrawNode) -> Iterator[tuple[DrawNode | None, int]]:
    """Every box with its nesting level (1 at the top), in reading order, for writers of
    nested blocks: an expanded SubTree's tree follows the SubTree one level deeper, then
    ``(None, level)`` closes that block. Iterative: any depth."""
    stack: list[tuple[DrawNode | None, int]] = [(root, 1)]
    while stack:
        node, level = stack.pop()
        yield node, level
        if node is None:
            continue
        if node.expanded:
            stack.append((None, level))
            stack.append((node.children[0], level + 1))
        else:
            stack.extend((child, level) for child in reversed(node.children))
