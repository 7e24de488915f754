"""``aiobt stats``: per-node counts and RUNNING durations of a logged run."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
import json
import sys
from typing import Final

from ..loggers.recorded import RecordedRun
from ..loggers.run_stats import NodeStats, node_stats
from ._common import EXIT_OK
from ._logs import add_log_arguments, read_log, seconds

HELP: Final = "per-node counts and durations of a .btlog or SQLite log"
DESCRIPTION: Final = (
    "For each node of a logged run: how often it went RUNNING, succeeded, failed, was "
    "skipped and was halted (RUNNING -> IDLE), and its RUNNING time (total, mean, max, in "
    "seconds). A node still RUNNING when the log ends is marked '*'; that period is not "
    "counted."
)
_COLUMNS: Final = (
    "node",
    "ID",
    "running",
    "success",
    "failure",
    "skipped",
    "halted",
    "total s",
    "mean s",
    "max s",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_log_arguments(parser)
    parser.add_argument(
        "--format", choices=("table", "json"), default="table", help="default: table"
    )


def _row(entry: NodeStats) -> list[str]:
    return [
        entry.node.path + (" *" if entry.unfinished else ""),
        entry.node.registration_id,
        str(entry.running),
        str(entry.successes),
        str(entry.failures),
        str(entry.skips),
        str(entry.halts),
        seconds(entry.total_us),
        seconds(entry.mean_us),
        seconds(entry.max_us),
    ]


def table(recorded: RecordedRun, stats: list[NodeStats]) -> str:
    """A header line and the aligned table (text columns left, numbers right)."""
    rows = [list(_COLUMNS), *(_row(entry) for entry in stats)]
    widths = [max(len(row[i]) for row in rows) for i in range(len(_COLUMNS))]
    lines = [f"tree {recorded.tree_id or '?'} ({recorded.kind} {recorded.path})"]
    for row in rows:
        cells = [
            cell.ljust(width) if i < 2 else cell.rjust(width)
            for i, (cell, width) in enumerate(zip(row, widths, strict=True))
        ]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines) + "\n"


def as_json(recorded: RecordedRun, stats: list[NodeStats]) -> str:
    """The same as an object: the tree, the log, and one entry per node (times in s)."""
    nodes = [
        {
            "uid": entry.node.uid,
            "path": entry.node.path,
            "id": entry.node.registration_id,
            "kind": entry.node.kind,
            "running": entry.running,
            "success": entry.successes,
            "failure": entry.failures,
            "skipped": entry.skips,
            "halted": entry.halts,
            "running_time": {
                "total": entry.total_us / 1e6,
                "mean": entry.mean_us / 1e6,
                "max": entry.max_us / 1e6,
            },
            "unfinished": entry.unfinished,
        }
        for entry in stats
    ]
    document = {"tree": recorded.tree_id, "log": recorded.path, "kind": recorded.kind}
    return json.dumps({**document, "nodes": nodes}, indent=2) + "\n"


def run(args: argparse.Namespace) -> int:
    recorded = read_log(args)
    stats = node_stats(recorded)
    form = as_json if args.format == "json" else table
    sys.stdout.write(form(recorded, stats))
    return EXIT_OK
