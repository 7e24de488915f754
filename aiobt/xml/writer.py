"""Trees and node models back to BT.CPP 4 XML (BT.CPP src/xml_parsing.cpp ``WriteTreeToXML``,
``writeTreeNodesModelXML``).

What BT.CPP 4.10 writes, element for element, so that Groot2 shows an aiobt tree and imports
an aiobt palette:

* ``write_tree_to_xml(tree)``: one ``<BehaviorTree ID=... _fullpath=...>`` per subtree
  instance (the main tree first, ``_fullpath=""``), each node named by its registration ID
  with its ``name`` (a SubTree: its ``ID`` instead), with metadata its ``_uid`` (and a
  SubTree's ``_fullpath``), its port values (defaults included), its pre/post conditions;
  then the ``<TreeNodesModel>`` of every node type the factory had registered.
* ``write_tree_nodes_model_xml(factory)``: the ``<TreeNodesModel>`` alone.

The text is printed as tinyxml2 prints it: no XML declaration, four spaces per level,
``<tag/>`` for an empty element, a port description as the element's text, every attribute
value escaped with the five XML entities and text with ``&amp; &lt; &gt;``, a final newline.
Attribute order is BT.CPP's where it is defined (port order is not: BT.CPP iterates an
``unordered_map``; aiobt writes the declaration order).

Python port types get BT.CPP's type names (``cpp_type_name``):

============================  =====================================================
Python type                   C++ type name written
============================  =====================================================
``None``, ``object``, ``Any``  ``BT::AnyTypeAllowed``
``bool``                      ``bool``
``int``                       ``int``
``float``                     ``double``
``str``                       ``std::string``
``NodeStatus``                ``BT::NodeStatus``
``list[T]``                   ``std::vector<T, std::allocator<T> >`` (T as above; a
                              ``str`` element is spelled ``std::__cxx11::basic_string<...>``)
any other class               its ``__name__`` (``Pose2D``, an ``IntEnum``'s name)
============================  =====================================================

A port's ``type_name`` (``input_port(..., type_name="unsigned int")``) overrides the table.
"""

from __future__ import annotations

__all__ = (
    "cpp_type_name",
    "default_value_string",
    "write_tree_nodes_model_xml",
    "write_tree_to_xml",
)

import enum
import json
import typing
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Final

from ..nodes.control_node import ControlNode
from ..nodes.decorator_node import DecoratorNode
from ..nodes.decorators.subtree_node import SubTreeNode
from ..ports import NO_DEFAULT, PortDirection, PortInfo
from ..status import NodeStatus
from .builder import CONDITION_ATTRIBUTES, registrations_of

if TYPE_CHECKING:
    from ..factory import BehaviorTreeFactory, NodeManifest, NodeRegistration
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

_INDENT: Final = "    "
_CXX_STRING: Final = (
    "std::__cxx11::basic_string<char, std::char_traits<char>, std::allocator<char> >"
)
_SCALAR_NAMES: Final[dict[object, str]] = {
    bool: "bool",
    int: "int",
    float: "double",
    str: "std::string",
    NodeStatus: "BT::NodeStatus",
}
_ANY_TYPE: Final = "BT::AnyTypeAllowed"
_DIRECTION_TAGS: Final = {
    PortDirection.INPUT: "input_port",
    PortDirection.OUTPUT: "output_port",
    PortDirection.INOUT: "inout_port",
}
#: The one port of BT.CPP's SubTree model. aiobt reads ``_autoremap`` in the builder (it is
#: not a valid port name for user nodes), so the model lists it here.
_SUBTREE_MODEL_PORTS: Final = (
    PortInfo(
        "_autoremap",
        PortDirection.INPUT,
        bool,
        False,
        "If true, all the ports with the same name will be remapped",
    ),
)


# -- type names and default values --------------------------------------------------------------
def cpp_type_name(port: PortInfo) -> str:
    """The C++ type name BT.CPP would print for ``port`` (see the module docstring's table)."""
    if port.type_name is not None:
        return port.type_name
    return _type_name(port.type, nested=False)


def _type_name(declared: object, *, nested: bool) -> str:
    if declared is None or declared is object or declared is typing.Any:
        return _ANY_TYPE
    if nested and declared is str:
        return _CXX_STRING
    scalar = _SCALAR_NAMES.get(declared)
    if scalar is not None:
        return scalar
    if typing.get_origin(declared) is list:
        (element,) = typing.get_args(declared) or (None,)
        inner = _type_name(element, nested=True)
        return _template("std::vector", inner, _template("std::allocator", inner))
    name = getattr(declared, "__name__", None)
    return name if isinstance(name, str) else str(declared)


def _template(name: str, *arguments: str) -> str:
    """``name<a, b>`` as the C++ demangler spells it: ``> >``, never ``>>``."""
    text = f"{name}<{', '.join(arguments)}"
    return text + (" >" if text.endswith(">") else ">")


def default_value_string(value: object) -> str | None:
    """A port default as BT.CPP's ``defaultValueString()`` prints it, or ``None`` if unset.

    Strings as they are, ``bool`` as ``true``/``false``, ``NodeStatus`` and other enums by
    name, integers in decimal, floats as C's ``%f`` (``0.250000``), lists as JSON.
    """
    if value is NO_DEFAULT:
        return None
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:f}"
    if isinstance(value, (list, tuple)):
        try:
            return json.dumps(list(value), separators=(",", ":"))
        except (TypeError, ValueError):
            return None
    return None


# -- a minimal tinyxml2-style printer -------------------------------------------------------------
_ATTRIBUTE_ESCAPES: Final = str.maketrans(
    {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&apos;"}
)
_TEXT_ESCAPES: Final = str.maketrans({"&": "&amp;", "<": "&lt;", ">": "&gt;"})


class _Element:
    """One element to print: tag, attributes in order, child elements or a text."""

    __slots__ = ("attributes", "children", "tag", "text")

    def __init__(self, tag: str, attributes: Iterable[tuple[str, str]] = ()) -> None:
        self.tag = tag
        self.attributes: dict[str, str] = {}
        for name, value in attributes:
            # tinyxml2's SetAttribute on an existing name replaces the value in place.
            self.attributes[name] = value
        self.children: list[_Element] = []
        self.text: str | None = None

    def add(self, child: _Element) -> _Element:
        self.children.append(child)
        return child


def _print(root: _Element) -> str:
    """The document as tinyxml2's XMLPrinter writes it (iterative: deep trees are fine)."""
    out: list[str] = []
    # (element, depth, closing): closing entries print the end tag of a parent.
    stack: list[tuple[_Element, int, bool]] = [(root, 0, False)]
    while stack:
        element, depth, closing = stack.pop()
        indent = _INDENT * depth
        if closing:
            out.append(f"{indent}</{element.tag}>\n")
            continue
        attributes = "".join(
            f' {name}="{value.translate(_ATTRIBUTE_ESCAPES)}"'
            for name, value in element.attributes.items()
        )
        if element.text is not None:
            text = element.text.translate(_TEXT_ESCAPES)
            out.append(f"{indent}<{element.tag}{attributes}>{text}</{element.tag}>\n")
        elif not element.children:
            out.append(f"{indent}<{element.tag}{attributes}/>\n")
        else:
            out.append(f"{indent}<{element.tag}{attributes}>\n")
            stack.append((element, depth, True))
            stack.extend((child, depth + 1, False) for child in reversed(element.children))
    return "".join(out)


def _document() -> _Element:
    return _Element("root", [("BTCPP_format", "4")])


# -- node models ----------------------------------------------------------------------------
def _model_element(manifest: NodeManifest) -> _Element:
    element = _Element(manifest.node_type.value, [("ID", manifest.registration_id)])
    ports = _SUBTREE_MODEL_PORTS if manifest.registration_id == "SubTree" else manifest.ports
    for port in ports:
        attributes = [("name", port.name), ("type", cpp_type_name(port))]
        default = default_value_string(port.default)
        if default is not None:
            attributes.append(("default", default))
        port_element = element.add(_Element(_DIRECTION_TAGS[port.direction], attributes))
        if port.description:
            port_element.text = port.description
    return element


def _add_models(
    root: _Element, registrations: Mapping[str, NodeRegistration], include_builtin: bool
) -> None:
    models = root.add(_Element("TreeNodesModel"))
    for registration_id in sorted(registrations):
        registration = registrations[registration_id]
        if include_builtin or not registration.builtin:
            models.add(_model_element(registration.manifest))


def write_tree_nodes_model_xml(factory: BehaviorTreeFactory, include_builtin: bool = False) -> str:
    """The ``<TreeNodesModel>`` of every node type registered in ``factory``, sorted by ID
    (BT.CPP ``writeTreeNodesModelXML``); the built-in nodes only with ``include_builtin``.

    The result is what Groot2 imports as a palette.
    """
    root = _document()
    _add_models(root, factory.registrations(), include_builtin)
    return _print(root)


# -- trees ------------------------------------------------------------------------------------
def _node_attributes(
    node: TreeNode, add_metadata: bool, registrations: Mapping[str, NodeRegistration]
) -> list[tuple[str, str]]:
    config = node.config
    attributes: list[tuple[str, str]] = []
    if isinstance(node, SubTreeNode):
        attributes.append(("ID", node.subtree_id))
        if add_metadata:
            attributes.append(("_fullpath", node.full_path))
    else:
        attributes.append(("name", node.name))
    if add_metadata:
        attributes.append(("_uid", str(node.uid)))
    attributes.extend(config.input_ports.items())
    registration = registrations.get(node.registration_id)
    if registration is not None and not isinstance(node, SubTreeNode):
        # The defaults BT.CPP adds to the node's input ports when the XML gives no value
        # (aiobt's builder keeps only the textual ones in the config).
        for port in registration.manifest.ports:
            if port.direction is PortDirection.OUTPUT or port.name in config.input_ports:
                continue
            default = default_value_string(port.default)
            if default is not None:
                attributes.append((port.name, default))
    attributes.extend(
        (port, value)
        for port, value in config.output_ports.items()
        if port not in config.input_ports
    )
    attributes.extend(
        (name, config.conditions[name])
        for name in CONDITION_ATTRIBUTES
        if name in config.conditions
    )
    return attributes


def _add_subtree(
    parent: _Element,
    top: TreeNode,
    add_metadata: bool,
    registrations: Mapping[str, NodeRegistration],
) -> None:
    stack: list[tuple[TreeNode, _Element]] = [(top, parent)]
    while stack:
        node, container = stack.pop()
        attributes = _node_attributes(node, add_metadata, registrations)
        element = container.add(_Element(node.registration_id, attributes))
        if isinstance(node, ControlNode) or (
            isinstance(node, DecoratorNode) and not isinstance(node, SubTreeNode)
        ):
            stack.extend((child, element) for child in reversed(list(node.iter_children())))


def write_tree_to_xml(
    tree: Tree, add_metadata: bool = True, add_builtin_models: bool = True
) -> str:
    """The instantiated ``tree`` as BT.CPP 4 XML (BT.CPP ``WriteTreeToXML``).

    This is what the Groot2 publisher sends as FULLTREE and what ``.btlog`` and SQLite logs
    embed (both with ``add_metadata`` and ``add_builtin_models`` true).

    Args:
        tree: a tree created by a ``BehaviorTreeFactory``.
        add_metadata: write each node's ``_uid`` and each SubTree's ``_fullpath``.
        add_builtin_models: list the built-in node types in ``<TreeNodesModel>`` too.
    """
    root = _document()
    registrations = registrations_of(tree)
    for info in tree.subtrees:
        behavior_tree = root.add(
            _Element("BehaviorTree", [("ID", info.tree_id), ("_fullpath", info.instance_name)])
        )
        if info.nodes:
            _add_subtree(behavior_tree, info.nodes[0], add_metadata, registrations)
    _add_models(root, registrations, add_builtin_models)
    return _print(root)
