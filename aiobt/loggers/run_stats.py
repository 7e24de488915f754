"""Per-node counts and RUNNING durations of a recorded run (``aiobt stats``)."""

from __future__ import annotations

__all__ = ("NodeStats", "node_stats")

from dataclasses import dataclass

from ..status import NodeStatus
from .node_table import LoggedNode
from .recorded import RecordedRun


@dataclass
class NodeStats:
    """What one node did in a run. Durations are microseconds."""

    node: LoggedNode
    #: Changes to RUNNING (each starts a RUNNING period).
    running: int = 0
    successes: int = 0
    failures: int = 0
    skips: int = 0
    #: Changes from RUNNING to IDLE: halted while it ran (IDLE after SUCCESS or FAILURE is
    #: the parent's reset, not a halt).
    halts: int = 0
    #: RUNNING periods that ended (a success, a failure or a halt after RUNNING).
    periods: int = 0
    total_us: int = 0
    max_us: int = 0
    #: Still RUNNING when the log ends (a cut or interrupted run): not in the durations.
    unfinished: bool = False

    @property
    def mean_us(self) -> float:
        """The mean RUNNING period (0 when none ended)."""
        return self.total_us / self.periods if self.periods else 0.0


def node_stats(run: RecordedRun) -> list[NodeStats]:
    """One ``NodeStats`` per node of the logged tree (by uid), and per unknown uid met."""
    stats = {uid: NodeStats(node) for uid, node in sorted(run.nodes.items())}
    started: dict[int, int] = {}
    for change in run.transitions:
        uid = change.node.uid
        entry = stats.get(uid)
        if entry is None:
            entry = stats[uid] = NodeStats(change.node)
        status = change.status
        if change.previous is NodeStatus.RUNNING and status is not NodeStatus.RUNNING:
            start = started.pop(uid, None)
            if start is not None:
                duration = change.time_us - start
                entry.periods += 1
                entry.total_us += duration
                entry.max_us = max(entry.max_us, duration)
        if status is NodeStatus.RUNNING and change.previous is not NodeStatus.RUNNING:
            entry.running += 1
            started[uid] = change.time_us
        elif status is NodeStatus.SUCCESS:
            entry.successes += 1
        elif status is NodeStatus.FAILURE:
            entry.failures += 1
        elif status is NodeStatus.SKIPPED:
            entry.skips += 1
        elif status is NodeStatus.IDLE and change.previous is NodeStatus.RUNNING:
            entry.halts += 1
    for uid in started:
        stats[uid].unfinished = True
    return list(stats.values())
