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
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final, TextIO

from ..observers._segments import CODES_PER_NODE, Batch, Pattern, Periods
from ..observers.batch import FLUSH_INTERVAL, BatchLogger, Transition
from ..status import NodeStatus
from ._files import open_text, writing

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: The ``schema`` of the first line; the number changes only with incompatible changes.
SCHEMA: Final = "aiobt.jsonl/1"

RUNNING = NodeStatus.RUNNING
_RUNNING: Final = int(RUNNING)
_STATUSES: Final = tuple(NodeStatus)
#: Status names by value (``NodeStatus.name`` is a property, slower than an index).
_STATUS_NAMES: Final = tuple(status.name for status in NodeStatus)


def _node_fields(node: TreeNode) -> str:
    return f'"uid":{node.uid},"path":{_dumps(node.full_path)}'


def _fragment(node: TreeNode, prev: NodeStatus, status: NodeStatus, duration: str = "") -> str:
    """A transition line after its time: ``"time_us":...,`` is the segment's."""
    return (
        f'{_node_fields(node)},"prev":"{_STATUS_NAMES[prev]}",'
        f'"status":"{_STATUS_NAMES[status]}"{duration}}}\n'
    )


class _Lines:
    """A pattern's lines after their times. A RUNNING period inside the pattern lasts 0 µs
    (one time); the ones that cross its edges depend on the times, and on what came before."""

    __slots__ = ("codes", "fragments", "nodes", "opened", "outer", "variants")

    def __init__(self, pattern: Pattern, table: Mapping[int, str], batch: Batch) -> None:
        self.nodes = batch.nodes
        self.codes = pattern.codes
        periods = Periods(pattern, batch.uids, _starts_running, pops=True)
        fragments = self.fragments = list(map(table.__getitem__, pattern.codes))
        for end in periods.inner:
            fragments[end] = self._with_duration(end, 0)
        self.outer = periods.outer
        #: The uids of the starts still open at the end of the pattern.
        self.opened = list(periods.opened)
        #: The durations of the outer ends (None: start unknown) -> the fragments with them.
        self.variants: dict[tuple[int | None, ...], list[str]] = {}

    def _with_duration(self, k: int, duration: int) -> str:
        index, rest = divmod(self.codes[k], CODES_PER_NODE)
        node, prev, status = self.nodes[index], _STATUSES[rest // 5], _STATUSES[rest % 5]
        return _fragment(node, prev, status, f',"duration_us":{duration}')

    def with_durations(self, durations: tuple[int | None, ...]) -> list[str]:
        fragments = self.variants.get(durations)
        if fragments is None:
            fragments = self.fragments.copy()
            for (k, _), duration in zip(self.outer, durations, strict=True):
                if duration is not None:
                    fragments[k] = self._with_duration(k, duration)
            if len(self.variants) < 16:
                self.variants[durations] = fragments
        return fragments


def _starts_running(prev: int, status: int) -> bool:
    return status == _RUNNING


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
        self._node_fields = {node.uid: _node_fields(node) for node in nodes}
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

    def _consume_batch(self, batch: Batch) -> None:
        # A segment's lines share their time: its prefix joined between the lines' ends
        # (derived once per pattern) makes them.
        table = self._recorder.table(_fragment, _fragment)

        def lines_of(pattern: Pattern) -> _Lines:
            return _Lines(pattern, table, batch)

        started = self._started
        parts: list[str] = []
        for pattern, timestamp in batch.segments:
            now = int(timestamp * 1e6)
            lines = pattern.derive(_Lines, lines_of)
            fragments = lines.fragments
            if lines.outer:  # RUNNING periods that started before this segment
                durations = [
                    None if (start := started.pop(uid, None)) is None else now - start
                    for _, uid in lines.outer
                ]
                if durations.count(None) != len(durations):
                    fragments = lines.with_durations(tuple(durations))
            if lines.opened:
                started.update(dict.fromkeys(lines.opened, now))
            prefix = f'{{"type":"transition","time_us":{now},'
            parts.append(prefix)
            parts.append(prefix.join(fragments))
        self._count += len(batch)
        self._write("".join(parts))
        self._flush_every_interval(batch.last_time)

    def _flush_every_interval(self, last_time: float) -> None:
        if last_time - self._last_flush >= FLUSH_INTERVAL:
            self._last_flush = last_time
            self._flush_output()

    def consume(self, transitions: Sequence[Transition]) -> None:
        """Each transition as it comes (``_consume_batch`` does the same faster)."""
        lines: list[str] = []
        started = self._started
        fields = self._node_fields
        names = _STATUS_NAMES
        for timestamp, node, prev, status in transitions:
            now = int(timestamp * 1e6)
            uid = node.uid
            node_fields = fields.get(uid)
            if node_fields is None:
                node_fields = fields[uid] = _node_fields(node)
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
        if transitions:
            self._flush_every_interval(transitions[-1][0])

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
