"""What a log needs to know of each node: uid, name, full path, registration ID, node type.

From a live tree (``tree_nodes``), or from the tree XML a ``.btlog`` or SQLite log embeds
(``nodes_from_tree_xml``: ``write_tree_to_xml(tree, True, True)`` of aiobt or BT.CPP).
"""

from __future__ import annotations

__all__ = ("LoggedNode", "check_uint16_uids", "main_tree_id", "nodes_from_tree_xml", "tree_nodes")

from dataclasses import dataclass
from typing import TYPE_CHECKING, Final

from lxml import etree

from ..errors import LoggerError

if TYPE_CHECKING:
    from ..tree import Tree

#: The largest uid the binary formats (.btlog, Groot2) can store: a uint16.
MAX_UID: Final = 0xFFFF


@dataclass(frozen=True, slots=True)
class LoggedNode:
    """One node of a logged tree."""

    uid: int
    name: str
    #: The unique path, e.g. ``"child_named/Sequence::5"``.
    path: str
    #: The ID it was created from (``"SubTree"`` for a SubTree).
    registration_id: str
    #: ``"Action"``, ``"Condition"``, ``"Control"``, ``"Decorator"``, ``"SubTree"`` (or ``""``
    #: when the log does not say).
    kind: str


def tree_nodes(tree: Tree) -> dict[int, LoggedNode]:
    """Every node of ``tree`` by uid, in ``tree.subtrees`` order."""
    nodes: dict[int, LoggedNode] = {}
    for info in tree.subtrees:
        for node in info.nodes:
            nodes[node.uid] = LoggedNode(
                node.uid, node.name, node.full_path, node.registration_id, node.node_type.value
            )
    return nodes


def check_uint16_uids(tree: Tree, what: str) -> None:
    """Raise ``LoggerError`` when a uid does not fit the uint16 of BT.CPP's binary formats."""
    count = sum(len(info.nodes) for info in tree.subtrees)
    largest = max((node.uid for info in tree.subtrees for node in info.nodes), default=0)
    if largest > MAX_UID:
        raise LoggerError(
            f"{what}: the tree has {count} nodes, but the format stores node uids as uint16 "
            f"(at most {MAX_UID})"
        )


def _is_comment(element: etree._Element) -> bool:
    return isinstance(element, (etree._Comment, etree._ProcessingInstruction))


def _kinds(root: etree._Element) -> dict[str, str]:
    kinds = {"SubTree": "SubTree"}
    for models in root.iterchildren("TreeNodesModel"):
        for model in models:
            node_id = model.get("ID")
            if not _is_comment(model) and node_id is not None:
                kinds[node_id] = model.tag
    return kinds


def _parse(xml: str) -> etree._Element:
    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=True)
    try:
        return etree.fromstring(xml.encode("utf-8"), parser)
    except etree.XMLSyntaxError as exc:
        raise LoggerError(f"the tree XML of the log does not parse: {exc}") from None


def main_tree_id(xml: str) -> str:
    """The ``ID`` of the first ``<BehaviorTree>`` (the main tree), or ``""``.

    Raises:
        LoggerError: the text is not XML.
    """
    for behavior_tree in _parse(xml).iterchildren("BehaviorTree"):
        return behavior_tree.get("ID") or ""
    return ""


def nodes_from_tree_xml(xml: str) -> dict[int, LoggedNode]:
    """The nodes of a tree written with metadata (``_uid``), by uid.

    Paths are rebuilt as BT.CPP builds them: the instance path of the ``<BehaviorTree>``
    (``_fullpath``), then the name, then ``::uid`` when the name is the registration ID; a
    SubTree's path is its own ``_fullpath``.

    Raises:
        LoggerError: the text is not XML, or a node has no ``_uid``.
    """
    root = _parse(xml)
    kinds = _kinds(root)
    nodes: dict[int, LoggedNode] = {}
    for behavior_tree in root.iterchildren("BehaviorTree"):
        instance = behavior_tree.get("_fullpath") or ""
        prefix = f"{instance}/" if instance else ""
        for element in behavior_tree.iterdescendants():
            if _is_comment(element):
                continue
            uid_text = element.get("_uid")
            if uid_text is None or not uid_text.isdigit():
                raise LoggerError(
                    f"the tree XML of the log has a <{element.tag}> without a valid _uid "
                    f"(line {element.sourceline})"
                )
            uid = int(uid_text)
            tag = element.tag
            if tag == "SubTree":
                subtree_id = element.get("ID") or ""
                path = element.get("_fullpath") or f"{prefix}{subtree_id}::{uid}"
                # The name is not written: it is the last segment of the path, without the
                # "::uid" BT.CPP adds to an unnamed SubTree.
                name = path.rsplit("/", 1)[-1].removesuffix(f"::{uid}")
            else:
                name = element.get("name") or tag
                path = prefix + name + (f"::{uid}" if name == tag else "")
            nodes[uid] = LoggedNode(uid, name, path, tag, kinds.get(tag, ""))
    return nodes
