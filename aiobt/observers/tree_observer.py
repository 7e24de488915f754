"""TreeObserver: per-node transition statistics (BT.CPP loggers/bt_observer.h, bt_observer.cpp).

Useful in tests: did this node run, how often did it fail, was it skipped::

    observer = TreeObserver(tree)
    await tree.tick_while_running()
    stats = observer.get_statistics("child_named/child_ok")
    assert (stats.success_count, stats.failure_count) == (1, 0)

Differs from BT.CPP:

* a node skipped by a pre-condition is counted (``skip_count``, ``transitions_count``): aiobt
  notifies ``IDLE -> SKIPPED -> IDLE``, BT.CPP notifies nothing;
* ``reset_statistics()`` works (BT.CPP declares it and never defines it);
* two nodes with the same full path (siblings with the same ``name``) do not make the
  constructor fail: their uids work, and the path is refused as ambiguous.
"""

from __future__ import annotations

__all__ = ("NodeStatistics", "TreeObserver")

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import compress
from typing import TYPE_CHECKING, Final

from ..errors import NodeLookupError
from ..status import NodeStatus
from ._segments import CODES_PER_NODE, Batch, Pattern
from .batch import BatchLogger, Transition

if TYPE_CHECKING:
    from ..tree import Tree

IDLE = NodeStatus.IDLE
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED
_STATUSES: Final = tuple(NodeStatus)
#: By ``code % 5`` (the new status): is it a completion (SUCCESS or FAILURE)?
_COMPLETED: Final = [status in (SUCCESS, FAILURE) for status in _STATUSES]
#: Distinct patterns pending at most before they are counted in.
_PENDING_PATTERNS: Final = 256


class _Summary:
    """What one pattern does to the statistics, whatever the pattern's time."""

    __slots__ = ("counts", "last")

    def __init__(self, pattern: Pattern, uids: Sequence[int]) -> None:
        codes = pattern.codes
        per_status: Counter[tuple[int, int]] = Counter()
        for code, count in Counter(codes).items():
            index, rest = divmod(code, CODES_PER_NODE)
            status = rest % 5
            if status:  # changes back to IDLE are not transitions
                per_status[uids[index], status] += count
        #: ``(uid, status, count)`` of the changes to each status but IDLE.
        self.counts = [(uid, _STATUSES[status], n) for (uid, status), n in per_status.items()]
        # The last change of each node, and its last completion (dicts keep the last value).
        indexes = map(CODES_PER_NODE.__rfloordiv__, codes)
        last = dict(zip(indexes, codes, strict=True))
        completions = list(compress(codes, map(_COMPLETED.__getitem__, map((5).__rmod__, codes))))
        completed_nodes = map(CODES_PER_NODE.__rfloordiv__, completions)
        completed = dict(zip(completed_nodes, completions, strict=True))
        #: ``(uid, status after the pattern, last completion or None)`` of each node in it.
        self.last = [
            (
                uids[index],
                _STATUSES[code % 5],
                _STATUSES[completed[index] % 5] if index in completed else None,
            )
            for index, code in last.items()
        ]


@dataclass
class NodeStatistics:
    """What happened to one node since the observer started (or was reset)."""

    #: The last completed result: SUCCESS or FAILURE (IDLE before the first).
    last_result: NodeStatus = IDLE
    #: The status after the last change, IDLE and SKIPPED included.
    current_status: NodeStatus = IDLE
    #: Changes to any status but IDLE.
    transitions_count: int = 0
    success_count: int = 0
    failure_count: int = 0
    skip_count: int = 0
    #: The timestamp of the last change (0.0 before the first): seconds, the time its tick
    #: started (see ``aiobt.observers.batch``).
    last_timestamp: float = 0.0


class TreeObserver(BatchLogger):
    """Counts the transitions of every node of ``tree``, by uid.

    Statistics are read through ``get_statistics(path_or_uid)`` or ``statistics``; they
    include every transition up to the moment they are read.
    """

    def __init__(self, tree: Tree) -> None:
        self._path_to_uids: dict[str, list[int]] = {}
        self._uid_to_path: dict[int, str] = {}
        for info in tree.subtrees:
            for node in info.nodes:
                self._path_to_uids.setdefault(node.full_path, []).append(node.uid)
                self._uid_to_path[node.uid] = node.full_path
        self._uid_to_path = dict(sorted(self._uid_to_path.items()))
        self._statistics: dict[int, NodeStatistics] = {
            uid: NodeStatistics() for uid in self._uid_to_path
        }
        #: The uid of each node index of the recorder's codes.
        self._uids: Sequence[int] | None = None
        #: Patterns delivered but not counted yet: how often, and the last time.
        self._pending: dict[Pattern, tuple[int, float]] = {}
        super().__init__(tree)

    def _consume_batch(self, batch: Batch) -> None:
        # Only how often each distinct pattern occurred and when it last did, in the order of
        # their last occurrences (a dict re-inserted keeps that order): the statistics are
        # computed from that when read (``_apply``).
        pending = self._pending
        for pattern, time in batch.segments:
            seen = pending.pop(pattern, None)
            if seen is None:
                pending[pattern] = (1, time)
            else:
                pending[pattern] = (seen[0] + 1, time)
        self._uids = batch.uids
        if len(pending) > _PENDING_PATTERNS:
            self._apply()

    def _apply(self) -> None:
        """Count the pending patterns in, each once (times how often it occurred)."""
        pending = self._pending
        uids = self._uids
        if not pending or uids is None:
            return
        statistics = self._statistics
        for pattern, (occurred, time) in pending.items():
            summary: _Summary = pattern.derive(_Summary, lambda p: _Summary(p, uids))
            for uid, status, count in summary.counts:
                stats = statistics.get(uid)
                if stats is None:
                    stats = statistics[uid] = NodeStatistics()
                count *= occurred
                stats.transitions_count += count
                if status is SUCCESS:
                    stats.success_count += count
                elif status is FAILURE:
                    stats.failure_count += count
                elif status is SKIPPED:
                    stats.skip_count += count
            for uid, current, completion in summary.last:
                stats = statistics.get(uid)
                if stats is None:
                    stats = statistics[uid] = NodeStatistics()
                stats.current_status = current
                stats.last_timestamp = time
                if completion is not None:
                    stats.last_result = completion
        pending.clear()

    def consume(self, transitions: Sequence[Transition]) -> None:
        statistics = self._statistics
        for timestamp, node, _prev, status in transitions:
            stats = statistics.get(node.uid)
            if stats is None:  # a node the tree did not list (made by hand): counted anyway
                stats = statistics[node.uid] = NodeStatistics()
            stats.current_status = status
            stats.last_timestamp = timestamp
            if status is IDLE:
                continue
            stats.transitions_count += 1
            if status is SUCCESS:
                stats.last_result = status
                stats.success_count += 1
            elif status is FAILURE:
                stats.last_result = status
                stats.failure_count += 1
            elif status is SKIPPED:
                stats.skip_count += 1

    def get_statistics(self, node: str | int) -> NodeStatistics:
        """The statistics of the node with this full path (``"sub/Sequence::5"``) or uid.

        Raises:
            NodeLookupError: no node has that path or uid, or the path names several nodes.
        """
        self._drain()
        self._apply()
        uid = node if isinstance(node, int) else self._uid_of(node)
        stats = self._statistics.get(uid)
        if stats is None:
            raise NodeLookupError(f"TreeObserver: no node with uid {uid} in the tree")
        return stats

    def _uid_of(self, path: str) -> int:
        uids = self._path_to_uids.get(path)
        if uids is None:
            raise NodeLookupError(f"TreeObserver: no node with the path '{path}' in the tree")
        if len(uids) > 1:
            raise NodeLookupError(
                f"TreeObserver: the path '{path}' names {len(uids)} nodes (uids "
                f"{', '.join(map(str, uids))}): ask by uid, or give them different names"
            )
        return uids[0]

    @property
    def statistics(self) -> Mapping[int, NodeStatistics]:
        """Every node's statistics, by uid (up to date when read)."""
        self._drain()
        self._apply()
        return self._statistics

    @property
    def path_to_uid(self) -> dict[str, int]:
        """Full path -> uid (a path shared by several nodes maps to the first of them)."""
        return {path: uids[0] for path, uids in self._path_to_uids.items()}

    @property
    def uid_to_path(self) -> dict[int, str]:
        """Uid -> full path, by increasing uid."""
        return dict(self._uid_to_path)

    def reset_statistics(self) -> None:
        """Start counting afresh: every node back to the initial statistics."""
        self._drain()
        self._pending.clear()
        for uid in self._statistics:
            self._statistics[uid] = NodeStatistics()
