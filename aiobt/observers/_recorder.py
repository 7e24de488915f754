"""The recorder of a tree's status changes: what the tick envelope calls on every change.

Observing a wide tree must cost its tick little (issue 9: the loggers and observers
together at most 1.3x the tick), and a tick makes thousands of changes: a Python call per
change, with a clock read, would triple it. So the envelope (``TreeNode.execute_tick``,
``set_status``, ``reset_status``, ``_notify``) does three C-level appends per change::

    trace = node._trace          # None when nothing observes the tree
    if trace is not None:
        sink = trace.sink
        sink.append(node); sink.append(prev); sink.append(status)

Three objects the tick holds anyway: nothing is allocated (a tuple per change would be, and
thousands of them alive make the garbage collector walk them), no cold memory is touched (a
prebuilt int per change costs more, in cache misses, than two more appends). ``sink`` is:

* inside a tick of the tree, with only batch loggers attached: the plain list of records,
  so each append is ``list.append`` itself;
* outside a tick (a halt from ``halt_tree()`` or a timer, the root's reset after a tick):
  ``_Stamped``, which takes ``TreeContext.observer_time()`` for that change;
* whenever per-change callbacks are subscribed (``StatusChangeLogger``, ``tree.changes()``,
  an unbatched ``BatchLogger``): ``_Dispatch``, which calls them on each change, as it
  happens.

Timestamps: a tick has one, ``TreeContext.observer_time()`` when it starts (the root's
``execute_tick`` is wrapped while anything observes the tree: the tree calls it once per
tick); every change of the tick carries it, for every observer. A change outside ticks is
stamped when it happens.

The records are cut into segments (a tick, or the changes outside ticks of one time), each
with its time, and handed to the batch loggers as a ``Batch`` of change codes (``_segments``)
at the end of a tick once ``BATCH_SIZE`` changes are waiting or ``FLUSH_INTERVAL`` seconds
have passed, and whenever a logger is flushed, closed, toggled, queried, attached or
detached.
"""

from __future__ import annotations

__all__ = ("BATCH_SIZE", "FLUSH_INTERVAL", "Recorder", "recorder_of")

import operator
import weakref
from collections.abc import Callable
from itertools import repeat
from typing import TYPE_CHECKING, Any, Final, Protocol

from ..status import NodeStatus
from ._segments import CODES_PER_NODE, Batch, PatternCache

if TYPE_CHECKING:
    from .._context import StatusCallback, TreeContext
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: Changes waiting before the end of a tick hands them to the loggers: few enough that the
#: list of records stays in the CPU's cache (a bigger one costs the tick more).
BATCH_SIZE: Final = 1 << 13
#: Seconds after which the end of a tick hands the waiting codes over anyway.
FLUSH_INTERVAL: Final = 0.1

_STATUSES: Final = tuple(NodeStatus)


class Receiver(Protocol):
    """What the recorder delivers to: a batch logger."""

    def _receive(self, batch: Batch) -> None: ...


class _ChangeSink:
    """A sink that handles each change on its own: the envelope appends a change as three
    items (node, previous, status); the third one completes it and calls ``changed``."""

    __slots__ = ("_recorder", "pending")

    def __init__(self, recorder: Recorder) -> None:
        self._recorder = recorder
        self.pending: list[Any] = []

    def append(self, item: Any) -> None:
        pending = self.pending
        pending.append(item)
        if len(pending) < 3:
            return
        node, prev, status = pending
        pending.clear()
        self.changed(node, prev, status)

    def changed(self, node: Any, prev: Any, status: Any) -> None:
        raise NotImplementedError


class _Stamped(_ChangeSink):
    """The sink outside ticks: each change gets its own time."""

    __slots__ = ()

    def changed(self, node: Any, prev: Any, status: Any) -> None:
        recorder = self._recorder
        timestamp = recorder.context.observer_time()
        recorder.mark(timestamp, merge=True)
        records = recorder.records
        records.append(node)
        records.append(prev)
        records.append(status)
        recorder.maybe_deliver(timestamp)


class _Dispatch(_ChangeSink):
    """The sink while per-change callbacks are subscribed: each is called on each change,
    as it happens."""

    __slots__ = ()

    def changed(self, node: Any, prev: Any, status: Any) -> None:
        recorder = self._recorder
        outside = not recorder.in_tick
        timestamp = recorder.context.observer_time() if outside else recorder.tick_time
        if recorder.loggers:
            if outside:
                recorder.mark(timestamp, merge=True)
            records = recorder.records
            records.append(node)
            records.append(prev)
            records.append(status)
        callbacks = recorder.callbacks
        if len(callbacks) == 1:
            callbacks[0](timestamp, node, prev, status)
        else:
            # A copy: a callback may close its logger, which removes it from the list.
            for callback in tuple(callbacks):
                callback(timestamp, node, prev, status)
        if outside and recorder.loggers:
            recorder.maybe_deliver(timestamp)


class Recorder:
    """One per observed tree: the sink of its nodes, its callbacks, its batch loggers.

    Invariant: every node of the tree has ``_trace`` set to this recorder while anything
    observes the tree (callbacks or batch loggers), and to None otherwise.
    """

    def __init__(self, tree: Tree) -> None:
        self.context: TreeContext = tree._context
        #: Every node of the tree, by the index its codes carry.
        self.nodes: list[TreeNode] = [node for info in tree.subtrees for node in info.nodes]
        self.uids = [node.uid for node in self.nodes]
        #: ``id(node)`` -> the code of its IDLE -> IDLE (``index * 25``).
        self._code_base = {id(node): i * CODES_PER_NODE for i, node in enumerate(self.nodes)}
        self._root = tree.root_node
        #: Per-change callbacks ``(timestamp, node, prev, status)``: the context's list, so
        #: that the tree sees who observes it.
        self.callbacks: list[StatusCallback] = self.context.observers
        self.loggers: list[Receiver] = []
        #: ``node, prev, status`` of each change since the last delivery, flat; where each
        #: segment starts in it, and the segment's time.
        self.records: list[Any] = []
        self.starts: list[int] = []
        self.times: list[float] = []
        self.patterns = PatternCache(self.codes)
        #: Nesting depth of root ticks in progress (0 or 1 but for odd re-entrant code).
        self.in_tick = 0
        #: The timestamp of the tick in progress (or of the last one).
        self.tick_time = 0.0
        self._deadline = 0.0
        self._stamped = _Stamped(self)
        self._dispatch = _Dispatch(self)
        self.sink: Any = self._stamped
        self._observed = False
        #: Per logger kind: tables by code (see ``table``).
        self._tables: dict[object, _Table] = {}

    # -- subscriptions ------------------------------------------------------------------------
    def add_callback(self, callback: StatusCallback) -> None:
        self.callbacks.append(callback)
        self._refresh()

    def remove_callback(self, callback: StatusCallback) -> None:
        self.callbacks.remove(callback)
        self._refresh()

    def attach(self, logger: Receiver) -> None:
        self.deliver()
        self.loggers.append(logger)
        self._refresh()

    def detach(self, logger: Receiver) -> None:
        self.deliver()
        self.loggers.remove(logger)
        if not self.loggers:
            self.patterns.clear()
        self._refresh()

    def _refresh(self) -> None:
        observed = bool(self.callbacks or self.loggers)
        if observed != self._observed:
            self._observed = observed
            trace = self if observed else None
            for node in self.nodes:
                node._trace = trace
        root_dict = self._root.__dict__
        if observed and "execute_tick" not in root_dict:
            root_dict["execute_tick"] = self._tick_hook(self._root.execute_tick)
        elif not observed and "execute_tick" in root_dict:
            del root_dict["execute_tick"]
        self.sink = self._sink()

    def _sink(self) -> Any:
        if self.callbacks:
            return self._dispatch
        return self.records if self.in_tick else self._stamped

    def _tick_hook(self, execute_tick: Callable[[], NodeStatus]) -> Callable[[], NodeStatus]:
        """The root's ``execute_tick`` with the tick's start marked around it: the tree
        calls it once per tick (BT.CPP ``tickRoot``), whatever drives the tree."""

        def tick() -> NodeStatus:
            self._begin_tick()
            try:
                return execute_tick()
            finally:
                self._end_tick()

        return tick

    # -- segments -----------------------------------------------------------------------------
    def _begin_tick(self) -> None:
        self.in_tick += 1
        if self.in_tick == 1:
            self._realign()
            self.tick_time = self.context.observer_time()
            if self.loggers:
                self.mark(self.tick_time, merge=False)
            self.sink = self._sink()

    def _end_tick(self) -> None:
        self.in_tick -= 1
        if self.in_tick == 0:
            self._realign()
            self.sink = self._sink()
            if self.times:
                self.maybe_deliver(self.times[-1])

    def _realign(self) -> None:
        """Drop a change cut in the middle of its three appends (by a KeyboardInterrupt
        between them): every change is whole again."""
        records = self.records
        cut = len(records) % 3
        if cut:
            del records[len(records) - cut :]
        self._stamped.pending.clear()
        self._dispatch.pending.clear()

    def mark(self, timestamp: float, *, merge: bool) -> None:
        """Start a segment at ``timestamp`` (a tick; with ``merge``, a change outside ticks,
        which joins the previous segment when that one has the same time)."""
        starts, times = self.starts, self.times
        if times:
            if merge and times[-1] == timestamp:
                return
            if starts[-1] == len(self.records):  # an empty segment (a tick with no change)
                times[-1] = timestamp
                return
        starts.append(len(self.records))
        times.append(timestamp)

    def maybe_deliver(self, timestamp: float) -> None:
        if len(self.records) >= 3 * BATCH_SIZE or timestamp >= self._deadline:
            self._deadline = timestamp + FLUSH_INTERVAL
            self.deliver()

    def deliver(self) -> None:
        """Hand the waiting changes to every batch logger, in order."""
        records = self.records
        if not records:
            return
        batch = Batch(
            self.nodes, self.uids, self.patterns.segments(records, self.starts, self.times)
        )
        # In place: the nodes' sink is this very list.
        records.clear()
        last_time = self.times[-1]
        self.starts.clear()
        self.times.clear()
        if self.in_tick:  # the rest of this tick is a segment of the same time
            self.mark(last_time, merge=False)
        for logger in tuple(self.loggers):
            logger._receive(batch)

    # -- what loggers derive from codes ---------------------------------------------------------
    def codes(self, records: list[Any]) -> list[int]:
        """The code of each change of ``records`` (``node, prev, status`` flat)."""
        bases = map(self._code_base.__getitem__, map(id, records[0::3]))
        pairs = map(operator.add, map(operator.mul, records[1::3], repeat(5)), records[2::3])
        return list(map(operator.add, bases, pairs))

    def table(self, key: object, entry: Callable[[TreeNode, NodeStatus, NodeStatus], Any]) -> Any:
        """``entry(node, prev, status)`` by code, one table per ``key`` (a logger kind):
        loggers map codes through its ``__getitem__`` at C speed. Entries are made when a
        code is first looked up."""
        table = self._tables.get(key)
        if table is None:
            table = self._tables[key] = _Table(self.nodes, entry)
        return table


class _Table(dict[int, Any]):
    """Code -> ``entry(node, prev, status)``, made on first lookup."""

    def __init__(
        self, nodes: list[TreeNode], entry: Callable[[TreeNode, NodeStatus, NodeStatus], Any]
    ) -> None:
        super().__init__()
        self._nodes = nodes
        self._entry = entry

    def __missing__(self, code: int) -> Any:
        index, rest = divmod(code, CODES_PER_NODE)
        value = self[code] = self._entry(
            self._nodes[index], _STATUSES[rest // 5], _STATUSES[rest % 5]
        )
        return value


_RECORDERS: weakref.WeakValueDictionary[int, Recorder] = weakref.WeakValueDictionary()


def recorder_of(tree: Tree) -> Recorder:
    """The recorder of ``tree`` (one per tree, kept while anything holds it).

    Keyed by the context's id, not the context: a recorder holds the nodes, which hold the
    context, so a weak-keyed entry would never go. The id is safe: a live recorder keeps its
    context alive.
    """
    key = id(tree._context)
    recorder = _RECORDERS.get(key)
    if recorder is None:
        recorder = _RECORDERS[key] = Recorder(tree)
    return recorder
