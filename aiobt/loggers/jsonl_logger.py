"""JsonLinesLogger: a tree's run as JSON lines, one event per line, for ``jq``, log pipelines
and scripts (aiobt's own format; the schema is in docs/observability.md).

Every line is a JSON object with a ``"type"``:

``tree`` (first line)
    ``schema`` (``"aiobt.jsonl/1"``), ``time_us`` (the logger's start, µs since the Unix
    epoch), ``tree_id``, ``nodes``: one object per node in uid order with ``uid``, ``path``,
    ``name``, ``id`` (registration ID), ``kind`` (``Action``, ``Condition``, ``Control``,
    ``Decorator``, ``SubTree``) and ``parent`` (the parent's uid, ``null`` for the root).
``transition`` (one per status change)
    ``time_us``, ``uid``, ``path``, ``prev``, ``status`` (``IDLE``, ``RUNNING``,
    ``SUCCESS``, ``FAILURE``, ``SKIPPED``), and ``duration_us`` when the change ends a RUNNING
    period.
``end`` (last line, written by ``close()``)
    ``time_us``, ``transitions`` (how many were written).
"""

from __future__ import annotations

__all__ = ("SCHEMA", "JsonLinesLogger")

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final, TextIO

from ..observers.batch import FLUSH_INTERVAL, BatchLogger, Transition
from ..status import NodeStatus
from ._files import open_text, writing

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: The ``schema`` of the first line; the number changes only with incompatible changes.
SCHEMA: Final = "aiobt.jsonl/1"

RUNNING = NodeStatus.RUNNING
#: Status names by value (``NodeStatus.name`` is a property, slower than an index).
_STATUS_NAMES: Final = tuple(status.name for status in NodeStatus)


def _parents(tree: Tree) -> dict[int, int | None]:
    parents: dict[int, int | None] = {tree.root_node.uid: None}
    stack: list[TreeNode] = [tree.root_node]
    while stack:
        node = stack.pop()
        for child in node.iter_children():
            parents[child.uid] = node.uid
            stack.append(child)
    return parents


class JsonLinesLogger(BatchLogger):
    """Write every status change of ``tree`` as a JSON line to ``target``.

    Args:
        tree: the tree to log.
        target: a file path (created, or overwritten), or an open text stream (left open
            by ``close()``).

    Raises:
        LoggerError: the file cannot be created or written.
    """

    def __init__(self, tree: Tree, target: str | Path | TextIO) -> None:
        if isinstance(target, (str, Path)):
            self._stream: TextIO = open_text(target, "JsonLinesLogger")
            self._owned = True
            self.name = str(target)
        else:
            self._stream = target
            self._owned = False
            self.name = getattr(target, "name", repr(target))
        self.start_us = time.time_ns() // 1000
        self._count = 0
        self._last_flush = time.time()
        self._started: dict[int, int] = {}
        parents = _parents(tree)
        nodes = sorted((node for info in tree.subtrees for node in info.nodes), key=_uid)
        #: uid -> the JSON text of `"uid":..,"path":..` (lines are formatted, not dumped:
        #: json.dumps per change would cost the tick ten times more).
        self._node_fields = {
            node.uid: f'"uid":{node.uid},"path":{_dumps(node.full_path)}' for node in nodes
        }
        header = {
            "type": "tree",
            "schema": SCHEMA,
            "time_us": self.start_us,
            "tree_id": tree.subtrees[0].tree_id,
            "nodes": [
                {
                    "uid": node.uid,
                    "path": node.full_path,
                    "name": node.name,
                    "id": node.registration_id,
                    "kind": node.node_type.value,
                    "parent": parents.get(node.uid),
                }
                for node in nodes
            ],
        }
        self._write(_dumps(header) + "\n")
        super().__init__(tree)

    def _write(self, text: str) -> None:
        with writing("JsonLinesLogger", self.name):
            self._stream.write(text)

    def consume(self, transitions: Sequence[Transition]) -> None:
        lines: list[str] = []
        started = self._started
        fields = self._node_fields
        names = _STATUS_NAMES
        for timestamp, node, prev, status in transitions:
            now = int(timestamp * 1e6)
            uid = node.uid
            node_fields = fields.get(uid)
            if node_fields is None:
                node_fields = fields[uid] = f'"uid":{uid},"path":{_dumps(node.full_path)}'
            duration = ""
            if prev is RUNNING:
                start = started.pop(uid, None)
                if start is not None:
                    duration = f',"duration_us":{now - start}'
            elif status is RUNNING:
                started[uid] = now
            lines.append(
                f'{{"type":"transition","time_us":{now},{node_fields},'
                f'"prev":"{names[prev]}","status":"{names[status]}"{duration}}}'
            )
        self._count += len(lines)
        if lines:
            self._write("\n".join(lines) + "\n")
        if transitions and transitions[-1][0] - self._last_flush >= FLUSH_INTERVAL:
            self._last_flush = transitions[-1][0]
            self._flush_output()

    def _flush_output(self) -> None:
        with writing("JsonLinesLogger", self.name):
            self._stream.flush()

    def _close_output(self) -> None:
        try:
            end = {"type": "end", "time_us": time.time_ns() // 1000, "transitions": self._count}
            self._write(_dumps(end) + "\n")
            self._flush_output()
        finally:
            if self._owned:
                self._stream.close()


def _uid(node: TreeNode) -> int:
    return node.uid


def _dumps(value: object) -> str:
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False)
