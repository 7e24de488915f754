"""The parsed BT.CPP 4 XML document as plain frozen data with source locations.

This is what :mod:`aiobt.xml.reader` produces and what the builder consumes. It knows nothing
about registered nodes, ports or the factory: it records what was written, where, and that the
document is structurally sound (see the reader's module docstring for what was checked).
Mirrors the data BT.CPP keeps from ``src/xml_parsing.cpp`` (its tinyxml2 elements).

Shape::

    Document
    ├── trees: TreeDefinition (tree_id, root: NodeElement, filename, line), in load order
    ├── node_models: NodeModel (kind, node_id, ports: PortModel...), from <TreeNodesModel>
    └── main_tree_to_execute, filename, line, warnings, included_files

    NodeElement (tag, node_id, explicit, subtree_id, attributes, children, filename, line)

``NodeElement`` compares and hashes by identity (``eq=False``), so it can key a dict of built
nodes, and a very deep tree never costs a deep recursive ``==``/``hash``; its ``repr`` is shallow.
"""

from __future__ import annotations

__all__ = (
    "EXPLICIT_TAGS",
    "SUBTREE_TAG",
    "Document",
    "NodeElement",
    "NodeModel",
    "PortDirection",
    "PortModel",
    "TreeDefinition",
)

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Final, Literal

from aiobt.errors import LoadWarning, XMLError

#: The tags of the explicit notation ``<Action ID="OpenDoor"/>``: the tag names the family,
#: the ``ID`` attribute the registration ID. ``SubTree`` is handled apart (see ``SUBTREE_TAG``).
EXPLICIT_TAGS: Final = frozenset({"Action", "Condition", "Control", "Decorator"})

#: The tag of a subtree reference ``<SubTree ID="TreeId"/>`` (and of a SubTree model entry).
SUBTREE_TAG: Final = "SubTree"

#: Direction of a port declared in ``<TreeNodesModel>``: ``input_port``, ``output_port``,
#: ``inout_port``.
PortDirection = Literal["input", "output", "inout"]


def _where(filename: str | None, line: int | None) -> str:
    parts: list[str] = []
    if filename is not None:
        parts.append(f'File "{filename}"')
    if line is not None:
        parts.append(f"line {line}")
    return ", ".join(parts) if parts else "<unknown location>"


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class NodeElement:
    """One node element inside a ``<BehaviorTree>``, as written.

    Attributes:
        tag: the element name as written: ``"Sequence"``, ``"Action"``, ``"SubTree"``,
            ``"OpenDoor"``.
        node_id: the registration ID to look up in the factory: the tag for the compact form
            (``<OpenDoor/>``), the ``ID`` attribute for the explicit forms
            (``<Action ID="OpenDoor"/>``, likewise ``Condition``, ``Control``, ``Decorator``),
            and ``"SubTree"`` for ``<SubTree ID="X"/>``.
        explicit: ``True`` for the explicit forms ``<Action|Condition|Control|Decorator ID=...>``.
            The family named by the tag is not checked against the registered type (as in
            BT.CPP). ``False`` for compact elements and for ``<SubTree>``.
        subtree_id: for ``<SubTree ID="X"/>``: ``"X"``, the ``<BehaviorTree>`` to instantiate;
            ``None`` for every other element.
        attributes: ``(name, value)`` pairs in document order, without ``ID`` (``name`` is
            kept). Values are as in the document after XML decoding: entities and character
            references are replaced, and, as XML requires, literal tabs and newlines inside
            an attribute value become spaces (write ``&#10;`` to keep a newline).
        children: the child node elements, in document order. ``<SubTree>`` never has any.
        filename: the file the element came from; ``None`` for text read without a filename.
        line: the 1-based line of the element's start tag (where its ``<`` is).
    """

    tag: str
    node_id: str
    explicit: bool
    subtree_id: str | None
    attributes: tuple[tuple[str, str], ...]
    children: tuple[NodeElement, ...]
    filename: str | None
    line: int

    def attrs(self) -> dict[str, str]:
        """The attributes as a new dict (``ID`` excluded, ``name`` included)."""
        return dict(self.attributes)

    def get(self, key: str, default: str | None = None) -> str | None:
        """The value of attribute *key*, or *default* when it is not written."""
        for name, value in self.attributes:
            if name == key:
                return value
        return default

    @property
    def name(self) -> str | None:
        """The ``name`` attribute (the instance name) when written, else ``None``."""
        return self.get("name")

    @property
    def instance_name(self) -> str:
        """The instance name BT.CPP uses: ``name`` when written, else the registration ID
        (the subtree ID for ``<SubTree>``)."""
        written = self.get("name")
        if written is not None:
            return written
        return self.subtree_id if self.subtree_id is not None else self.node_id

    @property
    def is_subtree(self) -> bool:
        """``True`` for ``<SubTree ID="..."/>``."""
        return self.subtree_id is not None

    @property
    def location(self) -> str:
        """``File "x.xml", line 12`` (or ``line 12`` for text without a filename)."""
        return _where(self.filename, self.line)

    def describe(self) -> str:
        """A short form of the start tag for messages: ``<Action ID="OpenDoor" name="d">``."""
        parts = [self.tag]
        if self.explicit or self.subtree_id is not None:
            parts.append(f'ID="{self.subtree_id if self.subtree_id is not None else self.node_id}"')
        written = self.get("name")
        if written is not None:
            parts.append(f'name="{written}"')
        return f"<{' '.join(parts)}>"

    def attribute_location(self, attribute: str, value: str | None = None) -> str:
        """Where an attribute is written, as script errors say it:
        ``File "x.xml", line 12, <Open name="o"> _skipIf="door"``.

        Args:
            attribute: the attribute's name.
            value: the text to show; default: the attribute's value in this element.
        """
        if value is None:
            value = self.get(attribute)
        written = f'{attribute}="{value}"' if value is not None else attribute
        return f"{self.location}, {self.describe()} {written}"

    def error(self, message: str) -> XMLError:
        """An :class:`~aiobt.errors.XMLError` located at this element (to ``raise``)."""
        return XMLError(message, filename=self.filename, line=self.line)

    def iter_nodes(self) -> Iterator[NodeElement]:
        """This element and all its descendants, depth-first pre-order (document order).

        Iterative, so a deep tree cannot exhaust the interpreter's recursion limit.
        """
        stack: list[NodeElement] = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))

    def __repr__(self) -> str:
        # Shallow on purpose: a tree of 100,000 nodes must not print 100,000 nodes.
        sub = f", subtree_id={self.subtree_id!r}" if self.subtree_id is not None else ""
        return (
            f"NodeElement(tag={self.tag!r}, node_id={self.node_id!r}{sub}, "
            f"line={self.line}, children={len(self.children)})"
        )


@dataclass(frozen=True, slots=True)
class TreeDefinition:
    """One ``<BehaviorTree>``.

    Attributes:
        tree_id: the ``ID`` attribute, or ``BehaviorTree_<n>`` for the lone ID-less tree of a
            document (``n`` counts such trees in load order within one read, from 0).
        root: its only child element.
        filename: the file it was written in (``None`` for text without a filename).
        line: the line of the ``<BehaviorTree>`` start tag.
        generated_id: ``True`` when ``tree_id`` was generated because no ``ID`` was written.
    """

    tree_id: str
    root: NodeElement
    filename: str | None
    line: int
    generated_id: bool = False

    @property
    def location(self) -> str:
        """``File "x.xml", line 3`` (or ``line 3``)."""
        return _where(self.filename, self.line)


@dataclass(frozen=True, slots=True)
class PortModel:
    """A port declared in ``<TreeNodesModel>``, e.g. Groot2's
    ``<input_port name="x" default="7" type="int">the description</input_port>``.

    Attributes:
        name: the ``name`` attribute.
        direction: ``"input"``, ``"output"`` or ``"inout"`` (from the element name).
        default: the ``default`` attribute as written (a literal or ``{key}``), or ``None``.
        description: the ``description`` attribute if written, else the element's text
            (stripped), else ``None``.
        type_name: the ``type`` attribute (a C++ type name as Groot2 writes it), or ``None``.
        line: the line of the port element.
    """

    name: str
    direction: PortDirection
    default: str | None
    description: str | None
    type_name: str | None = None
    line: int = 0


@dataclass(frozen=True, slots=True)
class NodeModel:
    """One entry of ``<TreeNodesModel>``.

    Only ``SubTree`` entries matter at run time (their ports and defaults apply to every
    ``<SubTree ID=...>`` of that tree, BT.CPP §4.9); the others are kept for tools.

    Attributes:
        kind: the entry's tag: ``Action``, ``Condition``, ``Control``, ``Decorator`` or
            ``SubTree``.
        node_id: its ``ID`` attribute.
        ports: its ``input_port``/``output_port``/``inout_port`` children, in document order.
        description: the text of a ``<description>`` child, stripped, or ``None``.
        filename: the file it was written in.
        line: the line of the entry.
    """

    kind: str
    node_id: str
    ports: tuple[PortModel, ...]
    description: str | None = None
    filename: str | None = None
    line: int = 0


@dataclass(frozen=True, slots=True)
class Document:
    """A whole read: the top document and everything it includes.

    Attributes:
        trees: every ``<BehaviorTree>`` in load order: as BT.CPP does, a document's includes
            are loaded (recursively, in order) before its own trees. Tree IDs are unique.
        main_tree_to_execute: the attribute of the top document's ``<root>``, or ``None``. It
            is not checked against ``trees`` (the builder does that, at creation time).
        node_models: the entries of every ``<TreeNodesModel>`` read, in load order.
        filename: the top document's file (``None`` for text without a filename).
        line: the line of the top document's ``<root>``.
        btcpp_format: the top document's ``BTCPP_format`` attribute (``"4"``) or ``None``.
        warnings: non-fatal remarks, each a :class:`~aiobt.errors.LoadWarning` naming its
            file and line (e.g. a missing ``BTCPP_format``, an ignored unknown element under
            ``<root>``); the factory issues them with :func:`warnings.warn` when it loads the
            document.
        included_files: the files read through ``<include>``, in the order they were read
            (each once, as shown in messages).
    """

    trees: tuple[TreeDefinition, ...]
    main_tree_to_execute: str | None
    node_models: tuple[NodeModel, ...]
    filename: str | None
    line: int = 1
    btcpp_format: str | None = None
    warnings: tuple[LoadWarning, ...] = ()
    included_files: tuple[str, ...] = ()

    def tree(self, tree_id: str) -> TreeDefinition | None:
        """The tree with this ID, or ``None``."""
        for tree in self.trees:
            if tree.tree_id == tree_id:
                return tree
        return None

    @property
    def tree_ids(self) -> tuple[str, ...]:
        """The tree IDs in load order."""
        return tuple(tree.tree_id for tree in self.trees)

    def subtree_ports(self, tree_id: str) -> dict[str, PortModel]:
        """The ports the ``<TreeNodesModel>`` declares for ``<SubTree ID="tree_id">``.

        Several ``SubTree`` entries with the same ID merge, a later port of the same name
        replacing an earlier one, as BT.CPP's parser does. Empty when there is no entry.
        """
        ports: dict[str, PortModel] = {}
        for model in self.node_models:
            if model.kind == SUBTREE_TAG and model.node_id == tree_id:
                for port in model.ports:
                    ports[port.name] = port
        return ports
