"""``aiobt replay``: a logged run in the terminal, one line per status change."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
import math
import sys
import time
from typing import Final

from ..loggers.recorded import RecordedRun, RecordedTransition
from ..status import NodeStatus
from ._common import EXIT_OK, CommandError
from ._logs import add_log_arguments, read_log, seconds

HELP: Final = "replay a .btlog or SQLite log in the terminal, node by node"
DESCRIPTION: Final = (
    "Print a logged run, one line per status change: the time since the run's first change, "
    "the node's full path, its previous and new status, and how long it was RUNNING when it "
    "stops. On a terminal the lines come at the pace of the run (--speed changes it); "
    "elsewhere, or with --no-wait, at once."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_log_arguments(parser)
    pace = parser.add_mutually_exclusive_group()
    pace.add_argument(
        "--speed",
        type=float,
        metavar="FACTOR",
        help="replay in real time times FACTOR (2: twice as fast), even when not on a terminal",
    )
    pace.add_argument("--no-wait", action="store_true", help="print every line at once")


def header(recorded: RecordedRun) -> str:
    """``Main (btlog run.btlog): 20 transitions over 0.153 s``."""
    count = len(recorded.transitions)
    span = recorded.transitions[-1].time_us if recorded.transitions else 0
    noun = "transition" if count == 1 else "transitions"
    return (
        f"tree {recorded.tree_id or '?'} ({recorded.kind} {recorded.path}): "
        f"{count} {noun} over {seconds(span)} s"
    )


def line(change: RecordedTransition, running_since: int | None) -> str:
    """``  0.050853 s  Wait::3  RUNNING -> SUCCESS  (RUNNING 0.050521 s)``."""
    text = (
        f"{seconds(change.time_us):>12} s  {change.node.path}  "
        f"{change.previous.name} -> {change.status.name}"
    )
    if running_since is not None:
        text += f"  (RUNNING {seconds(change.time_us - running_since)} s)"
    return text


def _speed(args: argparse.Namespace) -> float | None:
    """The pace factor, or ``None`` for no waiting."""
    if args.speed is not None:
        if not math.isfinite(args.speed) or args.speed <= 0:
            raise CommandError(f"--speed must be a positive number (got {args.speed})")
        return float(args.speed)
    if args.no_wait or not sys.stdout.isatty():
        return None
    return 1.0


def run(args: argparse.Namespace) -> int:
    speed = _speed(args)
    recorded = read_log(args)
    out = sys.stdout
    out.write(header(recorded) + "\n")
    started: dict[int, int] = {}
    begin = time.monotonic()
    for change in recorded.transitions:
        if speed is not None:
            delay = change.time_us / 1e6 / speed - (time.monotonic() - begin)
            if delay > 0:
                out.flush()
                time.sleep(delay)
        uid = change.node.uid
        since = None
        if change.previous is NodeStatus.RUNNING and change.status is not NodeStatus.RUNNING:
            since = started.pop(uid, None)
        if change.status is NodeStatus.RUNNING:
            started.setdefault(uid, change.time_us)
        out.write(line(change, since) + "\n")
    out.flush()
    return EXIT_OK
