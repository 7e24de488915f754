"""What ``aiobt replay`` and ``aiobt stats`` share: the LOG argument, reading it."""

from __future__ import annotations

__all__ = ("add_log_arguments", "read_log", "seconds")

import argparse

from ..errors import LoggerError
from ..loggers.recorded import RecordedRun, read_recorded_run
from ._common import CommandError


def add_log_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "log", metavar="LOG", help="a .btlog (FileLogger2) or a SQLite log (SqliteLogger)"
    )
    parser.add_argument(
        "--session",
        type=int,
        metavar="N",
        help="the session of a SQLite log to read (default: the last one)",
    )


def read_log(args: argparse.Namespace) -> RecordedRun:
    """The run ``args.log`` holds.

    Raises:
        CommandError: the log cannot be read, is neither kind, or is corrupt.
    """
    try:
        return read_recorded_run(args.log, session=args.session)
    except LoggerError as error:
        raise CommandError(str(error)) from None


def seconds(microseconds: float) -> str:
    """``0.050521`` for 50521 µs: seconds with microsecond digits."""
    return f"{microseconds / 1e6:.6f}"
