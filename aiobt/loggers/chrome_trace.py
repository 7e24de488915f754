"""A tree's run as a Chrome/Perfetto trace (the Trace Event Format's JSON array), for those who
would rather look than read: open the file in https://ui.perfetto.dev or ``chrome://tracing``.

Each node is a row (a "thread" named by its full path, in uid order, so the rows follow the
tree); each RUNNING period is a slice from the change to RUNNING to the change that ends it,
named by the node, its category the node type (``Action``, ``Control``...), its ``status``
argument the result (``SUCCESS``, ``FAILURE``, or ``IDLE`` when it was halted; ``RUNNING``
when the trace ended first). A node that completes in the tick that starts it, or is
skipped, is an instant event. Times are microseconds since the trace started (BT.CPP's
MinitraceLogger writes the same kind of file).

Live, with ``ChromeTraceLogger(tree, "run.json")``; or from a ``.btlog`` afterwards, with
``write_chrome_trace_from_btlog`` (``python -m aiobt.loggers run.btlog --chrome run.json``).
"""

from __future__ import annotations

__all__ = ("ChromeTraceBuilder", "ChromeTraceLogger", "write_chrome_trace_from_btlog")

import json
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final

from ..observers._segments import CODES_PER_NODE, Batch, Pattern, Periods
from ..observers.batch import FLUSH_INTERVAL, BatchLogger, Transition
from ..status import NodeStatus
from ._files import open_text, writing
from .node_table import LoggedNode, tree_nodes

if TYPE_CHECKING:
    from ..tree import Tree
    from .btlog import BtLog

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SKIPPED = NodeStatus.SKIPPED
_RUNNING: Final = int(RUNNING)
_STATUSES: Final = tuple(NodeStatus)
#: Where a segment's time goes in an event template (json.dumps never writes a raw NUL).
_TIME: Final = "\x00"

_PID: Final = 1
_STATUS_NAMES: Final = tuple(status.name for status in NodeStatus)


def _json(value: object) -> str:
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False)


class _NodeText:
    """The JSON fragments of one node's events, formatted once."""

    __slots__ = ("instant", "skipped", "slice")

    def __init__(self, node: LoggedNode) -> None:
        common = f'"pid":{_PID},"tid":{node.uid},"cat":{_json(node.kind or "Node")}'
        path = _json(node.path)
        self.slice = f'{common},"name":{_json(node.name)},"args":{{"path":{path},"status":'
        self.instant = f'"ph":"i","s":"t",{self.slice}'
        self.skipped = (
            f'"ph":"i","s":"t",{common},"name":{_json(node.name + " (skipped)")},'
            f'"args":{{"path":{path},"status":'
        )


class ChromeTraceBuilder:
    """Turns status changes into trace events, as JSON texts (see the module docstring).

    Args:
        nodes: the tree's nodes by uid.
        process_name: the name of the trace's one process (the tree).
    """

    def __init__(self, nodes: Mapping[int, LoggedNode], process_name: str) -> None:
        self._nodes = dict(nodes)
        self._process_name = process_name
        self._texts = {uid: _NodeText(node) for uid, node in self._nodes.items()}
        self._status: dict[int, NodeStatus] = {}
        self._started: dict[int, int] = {}

    def metadata(self) -> list[str]:
        """The events that name the process and the rows, and sort the rows by uid."""
        name = _json({"name": self._process_name})
        events = [f'{{"ph":"M","pid":{_PID},"name":"process_name","args":{name}}}']
        for uid, node in sorted(self._nodes.items()):
            head = f'{{"ph":"M","pid":{_PID},"tid":{uid}'
            events.append(f'{head},"name":"thread_name","args":{{"name":{_json(node.path)}}}}}')
            events.append(f'{head},"name":"thread_sort_index","args":{{"sort_index":{uid}}}}}')
        return events

    def _text(self, uid: int) -> _NodeText:
        text = self._texts.get(uid)
        if text is None:
            text = self._texts[uid] = _NodeText(LoggedNode(uid, f"uid {uid}", f"uid {uid}", "", ""))
        return text

    def add(
        self, time_us: int, uid: int, status: NodeStatus, prev: NodeStatus | None = None
    ) -> str | None:
        """The event one change makes (``time_us`` since the trace's start), if any.

        ``prev`` is the status before the change; by default, the one of the last change of
        that node given here (a ``.btlog`` has no previous status).
        """
        if prev is None:
            prev = self._status.get(uid, IDLE)
        self._status[uid] = status
        if status is RUNNING:
            self._started[uid] = time_us
            return None
        if prev is RUNNING:
            return self.slice(uid, self._started.pop(uid, time_us), time_us, status)
        if status is IDLE:
            return None
        return f'{{"ts":{time_us},{self.instant_head(uid, status)}"{_STATUS_NAMES[status]}"}}}}'

    def slice(self, uid: int, start: int, end: int, status: NodeStatus) -> str:
        """The event of a RUNNING period of ``uid`` that ``status`` ended."""
        return self.slice_text(uid, str(start), end - start, status)

    def slice_text(self, uid: int, start: str, duration: int, status: NodeStatus) -> str:
        """``slice`` with its start as text (a placeholder, in templates)."""
        return (
            f'{{"ph":"X","ts":{start},"dur":{duration},{self._text(uid).slice}'
            f'"{_STATUS_NAMES[status]}"}}}}'
        )

    def instant_head(self, uid: int, status: NodeStatus) -> str:
        """An instant event after its ``"ts":...,`` (its status last)."""
        text = self._text(uid)
        return text.skipped if status is SKIPPED else text.instant

    def add_batch(self, batch: Batch, origin: float) -> list[str]:
        """The events of a batch of changes (times in seconds, ``origin`` the trace's start)
        as texts of events joined by ``,\n``."""
        started = self._started
        texts: list[str] = []
        for pattern, timestamp in batch.segments:
            now = int((timestamp - origin) * 1e6)
            events: _Events = pattern.derive(_Events, self._events_of(batch))
            if events.chunks:
                time = str(now)
                for chunk in events.chunks:
                    if isinstance(chunk, list):  # the segment's time between the pieces
                        texts.append(time.join(chunk))
                    else:  # a RUNNING period that started before this segment
                        uid, status = chunk
                        texts.append(self.slice(uid, started.pop(uid, now), now, status))
            if events.opened:
                started.update(dict.fromkeys(events.opened, now))
        return texts

    def _events_of(self, batch: Batch) -> Callable[[Pattern], _Events]:
        def events(pattern: Pattern) -> _Events:
            return _Events(self, pattern, batch)

        return events

    def finish(self, time_us: int) -> list[str]:
        """Slices for the nodes still RUNNING at ``time_us`` (status ``RUNNING``)."""
        events = [
            f'{{"ph":"X","ts":{start},"dur":{time_us - start},{self._text(uid).slice}"RUNNING"}}}}'
            for uid, start in sorted(self._started.items())
        ]
        self._started.clear()
        return events


class _Events:
    """The events a pattern makes, whatever its time: runs of events whose only unknown is
    the segment's time (a slice inside the pattern lasts 0 µs) as the pieces between its
    occurrences, and ``(uid, status)`` for a slice that started before the pattern."""

    __slots__ = ("chunks", "opened")

    def __init__(self, builder: ChromeTraceBuilder, pattern: Pattern, batch: Batch) -> None:
        periods = Periods(pattern, batch.uids, _starts_running, pops=True)
        self.chunks: list[list[str] | tuple[int, NodeStatus]] = []
        #: The uids of the slices still open at the end of the pattern.
        self.opened = list(periods.opened)
        outer = {k for k, _ in periods.outer}
        run: list[str] = []  # events with _TIME where the segment's time goes
        for k, code in enumerate(pattern.codes):
            index, rest = divmod(code, CODES_PER_NODE)
            prev, status = _STATUSES[rest // 5], _STATUSES[rest % 5]
            uid = batch.uids[index]
            if status is RUNNING or (status is IDLE and prev is not RUNNING):
                continue
            name = _STATUS_NAMES[status]
            if prev is not RUNNING:
                run.append(f'{{"ts":{_TIME},{builder.instant_head(uid, status)}"{name}"}}}}')
            elif k not in outer:
                run.append(builder.slice_text(uid, _TIME, 0, status))
            else:
                self._close(run)
                self.chunks.append((uid, status))
        self._close(run)

    def _close(self, run: list[str]) -> None:
        if run:
            self.chunks.append(",\n".join(run).split(_TIME))
            run.clear()


def _starts_running(prev: int, status: int) -> bool:
    return status == _RUNNING


class _TraceFile:
    """A JSON array written event by event: ``[`` now, ``]`` on close."""

    def __init__(self, path: str | Path, what: str) -> None:
        self.path = path
        self.what = what
        self._stream = open_text(path, what)
        self._first = True
        self._write("[")

    def _write(self, text: str) -> None:
        with writing(self.what, self.path):
            self._stream.write(text)

    def events(self, events: Sequence[str]) -> None:
        if not events:
            return
        self._write(("\n" if self._first else ",\n") + ",\n".join(events))
        self._first = False

    def flush(self) -> None:
        with writing(self.what, self.path):
            self._stream.flush()

    def close(self) -> None:
        try:
            self._write("\n]\n")
        finally:
            self._stream.close()


class ChromeTraceLogger(BatchLogger):
    """Write the run of ``tree`` as a Chrome/Perfetto trace to ``filepath`` (``.json``).

    The file is a complete JSON array once the logger is closed; viewers also read it
    before (the closing ``]`` is optional in the Trace Event Format).

    Raises:
        LoggerError: the file cannot be created or written.
    """

    def __init__(self, tree: Tree, filepath: str | Path) -> None:
        self.path = Path(filepath)
        self._file = _TraceFile(filepath, "ChromeTraceLogger")
        self.start_us = time.time_ns() // 1000
        self._last_flush = time.time()
        self._builder = ChromeTraceBuilder(tree_nodes(tree), f"aiobt {tree.subtrees[0].tree_id}")
        self._file.events(self._builder.metadata())
        super().__init__(tree)

    def _consume_batch(self, batch: Batch) -> None:
        self._file.events(self._builder.add_batch(batch, self.start_us / 1e6))
        self._flush_every_interval(batch.last_time)

    def consume(self, transitions: Sequence[Transition]) -> None:
        """Each transition as it comes (``_consume_batch`` does the same faster)."""
        add = self._builder.add
        origin = self.start_us / 1e6
        events = [
            event
            for timestamp, node, prev, status in transitions
            if (event := add(int((timestamp - origin) * 1e6), node.uid, status, prev)) is not None
        ]
        self._file.events(events)
        if transitions:
            self._flush_every_interval(transitions[-1][0])

    def _flush_every_interval(self, last_time: float) -> None:
        if last_time - self._last_flush >= FLUSH_INTERVAL:
            self._last_flush = last_time
            self._file.flush()

    def _flush_output(self) -> None:
        self._file.flush()

    def _close_output(self) -> None:
        try:
            self._file.events(self._builder.finish(time.time_ns() // 1000 - self.start_us))
        finally:
            self._file.close()


def write_chrome_trace_from_btlog(log: BtLog, filepath: str | Path) -> None:
    """Convert a ``.btlog`` (read with ``read_btlog``) to a Chrome/Perfetto trace.

    Raises:
        LoggerError: the log's tree XML is broken, or the trace cannot be written.
    """
    builder = ChromeTraceBuilder(log.nodes(), f"aiobt {log.tree_id()}")
    trace = _TraceFile(filepath, "write_chrome_trace_from_btlog")
    try:
        trace.events(builder.metadata())
        events = [
            event
            for record in log.transitions
            if (event := builder.add(record.time_us, record.uid, record.status)) is not None
        ]
        trace.events(events)
        end = log.transitions[-1].time_us if log.transitions else 0
        trace.events(builder.finish(end))
    finally:
        trace.close()
