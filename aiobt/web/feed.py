"""What the viewer shows of one tree, kept without any web dependency: its structure, each
node's status as it changes, and its blackboards as JSON-ready values.

Status changes arrive through a :class:`~aiobt.observers.StatusChangeLogger` (synchronously,
in the tick) and are appended to a bounded log under a lock, so a viewer served from another
thread or event loop reads them safely. A reader that fell further behind than the log keeps
gets the whole state again instead of the changes.
"""

from __future__ import annotations

__all__ = ("TreeFeed", "jsonable")

import math
import threading
from collections import deque
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Final

from ..nodes.decorators.subtree_node import SubTreeNode
from ..observers import StatusChangeLogger
from ..status import NodeStatus

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: Status changes kept for readers that are behind (any number of nodes: a reader further
#: behind gets the whole state, one entry per node).
LOG_SIZE: Final = 65_536
#: Blackboard values are shown to this depth and length; deeper or longer is elided.
_MAX_DEPTH: Final = 6
_MAX_ITEMS: Final = 200
_MAX_TEXT: Final = 2_000


def jsonable(value: object, depth: int = 0) -> Any:
    """``value`` as JSON data: numbers, strings, booleans and None as they are (non-finite
    floats as strings), lists, tuples and string-keyed mappings element by element (bounded),
    anything else as its ``repr``."""
    if value is None or isinstance(value, (bool, int, str)):
        if isinstance(value, str) and len(value) > _MAX_TEXT:
            return value[:_MAX_TEXT] + "\u2026"
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 2**53:
            return str(value)  # JavaScript numbers would round it
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if depth < _MAX_DEPTH and isinstance(value, (list, tuple)):
        items = [jsonable(item, depth + 1) for item in value[:_MAX_ITEMS]]
        return items + (["\u2026"] if len(value) > _MAX_ITEMS else [])
    if depth < _MAX_DEPTH and isinstance(value, Mapping):
        out: dict[str, Any] = {}
        for index, (key, item) in enumerate(value.items()):
            if index >= _MAX_ITEMS:
                out["\u2026"] = "\u2026"
                break
            out[str(key)] = jsonable(item, depth + 1)
        return out
    text = repr(value)
    return text if len(text) <= _MAX_TEXT else text[:_MAX_TEXT] + "\u2026"


class _Recorder(StatusChangeLogger):
    def __init__(self, tree: Tree, feed: TreeFeed) -> None:
        super().__init__(tree)
        self._feed = feed

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        self._feed._record(node, status)


class TreeFeed:
    """One tree as the viewer sees it.

    Args:
        tree: the tree to show; its status changes are recorded from now on.
        label: its title on the page (default: the main tree's ID).
    """

    def __init__(self, tree: Tree, label: str | None = None) -> None:
        self.tree = tree
        self.label = label if label is not None else tree.subtrees[0].tree_id
        self._nodes: list[TreeNode] = list(tree.iter_nodes())
        self._index = {id(node): index for index, node in enumerate(self._nodes)}
        self._lock = threading.Lock()
        self._seq = 0
        self._log: deque[tuple[int, int, str]] = deque(maxlen=LOG_SIZE)
        self._last_active: dict[int, str] = {}
        self._recorder = _Recorder(tree, self)

    def close(self) -> None:
        """Stop recording the tree's status changes."""
        self._recorder.close()

    def _record(self, node: TreeNode, status: NodeStatus) -> None:
        index = self._index.get(id(node))
        if index is None:
            return
        with self._lock:
            self._seq += 1
            self._log.append((self._seq, index, status.name))
            if status is not NodeStatus.IDLE:
                self._last_active[index] = status.name

    def structure(self) -> dict[str, Any]:
        """The nodes in pre-order, each with its children's indexes, kind, ports and path."""
        nodes = []
        for node in self._nodes:
            config = node.config
            entry: dict[str, Any] = {
                "name": node.name,
                "id": node.registration_id or type(node).__name__,
                "kind": node.node_type.value,
                "path": node.full_path,
                "uid": node.uid,
                "children": [self._index[id(child)] for child in node.iter_children()],
            }
            if isinstance(node, SubTreeNode):
                entry["subtree"] = node.subtree_id
            ports = {**config.input_ports, **config.output_ports}
            if ports:
                entry["ports"] = {
                    name: [value, _direction(name, config.input_ports, config.output_ports)]
                    for name, value in ports.items()
                }
            nodes.append(entry)
        return {"label": self.label, "root": 0, "nodes": nodes}

    def state(self) -> tuple[int, list[list[Any]]]:
        """The current status of every node: ``(seq, [[index, status, last active], ...])``."""
        with self._lock:
            seq = self._seq
            last = dict(self._last_active)
        return seq, [
            [index, node.status.name, last.get(index)] for index, node in enumerate(self._nodes)
        ]

    def changes(self, since: int) -> tuple[int, list[list[Any]]] | None:
        """The nodes changed after ``since``, each once with its latest status, as
        ``(seq, [[index, status, last active], ...])``; ``None`` when the log no longer
        reaches back that far (call :meth:`state`)."""
        with self._lock:
            seq = self._seq
            if seq == since:
                return seq, []
            if not self._log or self._log[0][0] > since + 1:
                return None
            latest: dict[int, str] = {}
            for entry_seq, index, status in reversed(self._log):
                if entry_seq <= since:
                    break
                latest.setdefault(index, status)
            last = {index: self._last_active.get(index) for index in latest}
        return seq, [[index, status, last[index]] for index, status in latest.items()]

    def blackboards(self) -> list[dict[str, Any]]:
        """Each scope's local entries (the main tree first, then each SubTree instance)."""
        scopes = []
        for info in self.tree.subtrees:
            try:
                values = info.blackboard.snapshot()
            except RuntimeError:  # changed by another thread while copied: next time
                values = {}
            scopes.append(
                {
                    "scope": info.instance_name or info.tree_id,
                    "tree": info.tree_id,
                    "entries": {key: jsonable(value) for key, value in sorted(values.items())},
                }
            )
        return scopes


def _direction(name: str, inputs: Mapping[str, str], outputs: Mapping[str, str]) -> str:
    if name in inputs and name in outputs:
        return "inout"
    return "input" if name in inputs else "output"
