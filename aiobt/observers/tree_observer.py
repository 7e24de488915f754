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

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import NodeLookupError
from ..status import NodeStatus
from .batch import BatchLogger, Transition

if TYPE_CHECKING:
    from ..tree import Tree

IDLE = NodeStatus.IDLE
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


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
    #: ``time.time()`` of the last change (0.0 before the first).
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
        super().__init__(tree)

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
        for uid in self._statistics:
            self._statistics[uid] = NodeStatistics()
