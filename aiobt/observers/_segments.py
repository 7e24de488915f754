"""Batches of change codes as the recorder delivers them: segments of one time each, whose
code sequences (patterns) are shared when they repeat.

A tree ticked in a loop makes the same changes tick after tick. The recorder cuts its
records into segments (a tick, or changes outside ticks) and looks each one up among the
recent patterns (comparing the records by identity, at C speed): a repeated tick is the same
``Pattern`` object, so what a logger derives from its change codes (the bytes of its
``.btlog`` records, its SQL values, its counts) is computed once and reused, and the
loggers' per-change work is a ``join`` or a multiplication. A pattern seen once costs what
deriving it costs, done with C-level ``map``s over per-code tables.
"""

from __future__ import annotations

__all__ = ("CODES_PER_NODE", "Batch", "Pattern", "PatternCache", "Periods", "running_changes")

from collections.abc import Callable, Sequence
from itertools import compress
from typing import TYPE_CHECKING, Any, Final, TypeVar

from ..status import NodeStatus

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode

#: A change code is ``node index * 25 + prev * 5 + status``.
CODES_PER_NODE: Final = 25
#: Codes kept in the pattern cache at most; beyond, it starts afresh.
PATTERN_CODES: Final = 1 << 18

_STATUSES: Final = tuple(NodeStatus)
_RUNNING: Final = int(NodeStatus.RUNNING)
_IDLE: Final = int(NodeStatus.IDLE)
T = TypeVar("T")


class Pattern:
    """A sequence of changes: their records (``node, prev, status`` flat) and codes, with
    what loggers derived from it (``derive``).

    Invariant: never modified (patterns are shared by every batch that holds the same
    sequence).
    """

    __slots__ = ("codes", "derived", "records")

    def __init__(self, records: list[Any], codes: list[int]) -> None:
        self.records = records
        self.codes = codes
        self.derived: dict[object, Any] = {}

    def derive(self, key: object, compute: Callable[[Pattern], T]) -> T:
        """``compute(self)``, once per ``key`` (a logger kind)."""
        derived = self.derived
        if key in derived:
            value: T = derived[key]
            return value
        value = derived[key] = compute(self)
        return value

    def __len__(self) -> int:
        return len(self.codes)


class PatternCache:
    """The patterns of recent segments (bounded by ``PATTERN_CODES`` codes).

    Args:
        codes: the codes of a segment's records.
    """

    def __init__(self, codes: Callable[[list[Any]], list[int]]) -> None:
        self._codes = codes
        self._by_codes: dict[tuple[int, ...], Pattern] = {}
        self._size = 0
        #: The last two distinct patterns: a tick and the root's reset after it alternate.
        self._recent: list[Pattern] = []

    def clear(self) -> None:
        self._by_codes.clear()
        self._recent.clear()
        self._size = 0

    def pattern(self, records: list[Any]) -> Pattern:
        recent = self._recent
        for pattern in recent:
            if pattern.records == records:
                break
        else:
            codes = self._codes(records)
            key = tuple(codes)
            found = self._by_codes.get(key)
            if found is None:
                if self._size + len(codes) > PATTERN_CODES:
                    self.clear()
                found = self._by_codes[key] = Pattern(records, codes)
                self._size += len(codes)
            pattern = found
        if not recent or recent[0] is not pattern:
            self._recent = [pattern, *recent[:1]]
        return pattern

    def segments(
        self, records: list[Any], starts: list[int], times: list[float]
    ) -> list[tuple[Pattern, float]]:
        """``records`` cut at ``starts`` into ``(pattern, time)`` segments (empty ones
        dropped)."""
        ends = [*starts[1:], len(records)]
        return [
            (self.pattern(records[start:end]), time)
            for start, end, time in zip(starts, ends, times, strict=True)
            if end > start
        ]


def running_changes(pattern: Pattern) -> list[tuple[int, int]]:
    """``(position, code)`` of the changes of ``pattern`` to or from RUNNING, in order: the
    ones that start or end a RUNNING period (loggers compute durations from them)."""
    return pattern.derive(_running_changes, _running_changes)


def _running_changes(pattern: Pattern) -> list[tuple[int, int]]:
    codes = pattern.codes
    flags = map(_RUNNING_FLAGS.__getitem__, map(CODES_PER_NODE.__rmod__, codes))
    positions = list(compress(range(len(codes)), flags))
    return [(k, codes[k]) for k in positions]


class Periods:
    """The RUNNING periods of a pattern, as a logger of their durations sees them.

    A change from RUNNING ends a period; one that ``starts`` (by the logger's rule) starts
    one. An end whose start is in the pattern, before it, is ``inner``: its duration is the
    same at every occurrence (in positions, or 0 when the whole pattern has one time). An
    end whose start came before the pattern is ``outer``: the logger looks its start up.
    ``opened`` are what the logger must remember afterwards: the starts left open at the end
    of the pattern (``pops``: an end forgets its start), or every node's last start.

    Args:
        pattern: the pattern.
        uids: the uid of each node index.
        starts: ``starts(prev, status)`` (as ints) for a change to RUNNING.
        pops: whether an end forgets its start (JSON lines, Chrome) or not (SQLite, as
            BT.CPP's).
    """

    __slots__ = ("inner", "opened", "outer")

    def __init__(
        self,
        pattern: Pattern,
        uids: Sequence[int],
        starts: Callable[[int, int], bool],
        *,
        pops: bool,
    ) -> None:
        #: end position -> its start's position.
        self.inner: dict[int, int] = {}
        #: ``(end position, uid)``, in order.
        self.outer: list[tuple[int, int]] = []
        #: uid -> the position of its start.
        self.opened: dict[int, int] = {}
        opened = self.opened
        for k, code in running_changes(pattern):
            index, rest = divmod(code, CODES_PER_NODE)
            prev, status = divmod(rest, 5)
            uid = uids[index]
            if prev == _RUNNING:
                start = opened.pop(uid, None) if pops else opened.get(uid)
                if start is None:
                    self.outer.append((k, uid))
                else:
                    self.inner[k] = start
            elif starts(prev, status):
                opened[uid] = k


#: By ``code % 25``: does the change involve RUNNING (prev or new status)?
_RUNNING_FLAGS: Final = [
    prev == _RUNNING or status == _RUNNING for prev in range(5) for status in range(5)
]


def _without_idle(pattern: Pattern) -> Pattern:
    keep = [code % 5 != _IDLE for code in pattern.codes]
    records = pattern.records
    kept = [records[3 * k + j] for k in compress(range(len(keep)), keep) for j in range(3)]
    return Pattern(kept, list(compress(pattern.codes, keep)))


class Batch:
    """The changes handed to the batch loggers at once: ``(pattern, time)`` segments, in
    order. ``nodes`` and ``uids`` map a code's node index (``code // 25``) to the node and
    its uid."""

    __slots__ = ("nodes", "segments", "uids")

    def __init__(
        self,
        nodes: Sequence[TreeNode],
        uids: Sequence[int],
        segments: list[tuple[Pattern, float]],
    ) -> None:
        self.nodes = nodes
        self.uids = uids
        self.segments = segments

    def __len__(self) -> int:
        return sum(len(pattern) for pattern, _ in self.segments)

    @property
    def last_time(self) -> float:
        """The time of the last segment."""
        return self.segments[-1][1] if self.segments else 0.0

    def without_idle(self) -> Batch:
        """The same changes but those back to IDLE (patterns derived once)."""
        segments = [
            (pattern.derive(_without_idle, _without_idle), time) for pattern, time in self.segments
        ]
        return Batch(self.nodes, self.uids, [(p, t) for p, t in segments if p.codes])

    def transitions(self) -> list[tuple[float, TreeNode, NodeStatus, NodeStatus]]:
        """Every change as ``(timestamp, node, prev, status)``: the generic form."""
        nodes = self.nodes
        statuses = _STATUSES
        out: list[tuple[float, TreeNode, NodeStatus, NodeStatus]] = []
        append = out.append
        for pattern, time in self.segments:
            for code in pattern.codes:
                index, rest = divmod(code, CODES_PER_NODE)
                append((time, nodes[index], statuses[rest // 5], statuses[rest % 5]))
        return out
