"""What the viewer shows of a recorded run (a ``.btlog``): the logged tree's structure, as
:class:`~aiobt.web.feed.TreeFeed` gives a live one's, and every node's status at any time
of the run. Kept without any web dependency.

The structure is rebuilt from the tree XML the log embeds (``write_tree_to_xml(tree, True,
True)``): each ``<SubTree>`` gets as its child the root of the ``<BehaviorTree>`` with the same
``_fullpath``, so node indexes are the pre-order of the tree that ran.
"""

from __future__ import annotations

__all__ = ("ReplayFeed",)

from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from lxml import etree

from ..errors import LoggerError
from ..loggers.btlog import BtLog, read_btlog
from ..loggers.node_table import LoggedNode, nodes_from_tree_xml
from ..status import NodeStatus

#: Attributes of a node element that are metadata, not ports.
_METADATA: Final = frozenset({"name", "_uid", "_fullpath"})
_DIRECTIONS: Final = {"input_port": "input", "output_port": "output", "inout_port": "inout"}


@dataclass
class _History:
    """One node's transitions, in time order (µs since the log's start)."""

    times: list[int] = field(default_factory=list)
    statuses: list[str] = field(default_factory=list)
    #: The same, for the non-IDLE statuses only: what a node that went back to IDLE last was.
    active_times: list[int] = field(default_factory=list)
    active_statuses: list[str] = field(default_factory=list)

    def at(self, time_us: int) -> tuple[str, str | None]:
        index = bisect_right(self.times, time_us)
        status = self.statuses[index - 1] if index else NodeStatus.IDLE.name
        active = bisect_right(self.active_times, time_us)
        return status, self.active_statuses[active - 1] if active else None


class ReplayFeed:
    """A recorded run as the viewer shows it.

    Args:
        path: the ``.btlog`` file (written by aiobt's or BT.CPP's FileLogger2).
        label: its title on the page (default: the tree's ID and the file's name).

    Raises:
        LoggerError: the file cannot be read, is not a FileLogger2 log, or its tree XML is
            not the one a FileLogger2 writes.
    """

    def __init__(self, path: str | Path, label: str | None = None) -> None:
        self.path = Path(path)
        log = read_btlog(self.path)
        self.log: BtLog = log
        tree_id = log.tree_id()
        self.label = label if label is not None else f"{tree_id} (replay of {self.path.name})"
        self._nodes = _structure(log.xml, self.path)
        index_of_uid = {node["uid"]: index for index, node in enumerate(self._nodes)}
        self._histories = [_History() for _ in self._nodes]
        for record in log.transitions:
            index = index_of_uid.get(record.uid)
            if index is None:
                continue  # a uid the XML does not have: nothing on the page to colour
            history = self._histories[index]
            history.times.append(record.time_us)
            history.statuses.append(record.status.name)
            if record.status is not NodeStatus.IDLE:
                history.active_times.append(record.time_us)
                history.active_statuses.append(record.status.name)
        #: The run's length: the time of the last transition, µs since the log's start.
        self.duration_us = max((record.time_us for record in log.transitions), default=0)

    def structure(self) -> dict[str, Any]:
        """The nodes in pre-order, as :meth:`TreeFeed.structure` gives them, and the run."""
        return {
            "label": self.label,
            "root": 0,
            "nodes": self._nodes,
            "replay": {
                "file": self.path.name,
                "start_us": self.log.start_us,
                "duration_us": self.duration_us,
                "transitions": len(self.log.transitions),
            },
        }

    def state_at(self, time_us: int) -> list[list[Any]]:
        """Every node's status at ``time_us`` (µs since the log's start; a transition at that
        very time counts): ``[[index, status, last active], ...]`` like ``TreeFeed.state``."""
        return [[index, *history.at(time_us)] for index, history in enumerate(self._histories)]


def _structure(xml: str, path: Path) -> list[dict[str, Any]]:
    """The logged tree's nodes in pre-order, each with its children's indexes."""
    try:
        logged = nodes_from_tree_xml(xml)
    except LoggerError as error:
        raise LoggerError(f"'{path}': {error}") from None
    # nodes_from_tree_xml parsed it already: it is XML.
    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=True)
    root = etree.fromstring(xml.encode("utf-8"), parser)
    instances: dict[str, etree._Element] = {}
    for behavior_tree in root.iterchildren("BehaviorTree"):
        instances.setdefault(behavior_tree.get("_fullpath") or "", behavior_tree)
    directions = _port_directions(root)
    main = instances.get("")
    first = _first_node(main) if main is not None else None
    if first is None:
        raise LoggerError(f"'{path}': the log's tree XML has no main <BehaviorTree> with a node")
    nodes: list[dict[str, Any]] = []
    # Pre-order without recursion (trees may be deep): (element, the parent's index).
    stack: list[tuple[etree._Element, int | None]] = [(first, None)]
    while stack:
        element, parent = stack.pop()
        index = len(nodes)
        node = logged[int(element.get("_uid", "0"))]
        nodes.append(_entry(element, node, directions))
        if parent is not None:
            nodes[parent]["children"].append(index)
        if node.registration_id == "SubTree":
            instance = instances.get(element.get("_fullpath") or "")
            child = _first_node(instance) if instance is not None else None
            children = [child] if child is not None else []
        else:
            children = _elements(element)
        stack.extend((child, index) for child in reversed(children))
    return nodes


def _elements(parent: etree._Element) -> list[etree._Element]:
    """The child elements of ``parent``, without comments and processing instructions."""
    return [
        child
        for child in parent
        if not isinstance(child, (etree._Comment, etree._ProcessingInstruction))
    ]


def _first_node(behavior_tree: etree._Element) -> etree._Element | None:
    return next(iter(_elements(behavior_tree)), None)


def _port_directions(root: etree._Element) -> dict[str, dict[str, str]]:
    """``{node ID: {port: direction}}`` from the log's ``<TreeNodesModel>``."""
    models: dict[str, dict[str, str]] = {}
    for section in root.iterchildren("TreeNodesModel"):
        for model in _elements(section):
            node_id = model.get("ID")
            if node_id is None:
                continue
            models[node_id] = {
                port.get("name") or "": _DIRECTIONS[port.tag]
                for port in _elements(model)
                if port.tag in _DIRECTIONS
            }
    return models


def _entry(
    element: etree._Element, node: LoggedNode, directions: dict[str, dict[str, str]]
) -> dict[str, Any]:
    subtree = node.registration_id == "SubTree"
    entry: dict[str, Any] = {
        "name": node.name,
        "id": node.registration_id,
        "kind": node.kind or "Node",
        "path": node.path,
        "uid": node.uid,
        "children": [],
    }
    if subtree:
        entry["subtree"] = element.get("ID") or ""
    known = directions.get(node.registration_id, {})
    ports = {
        str(name): [str(value), known.get(str(name), "input")]
        for name, value in element.attrib.items()
        if name not in _METADATA and not (subtree and name == "ID")
    }
    if ports:
        entry["ports"] = ports
    return entry
