"""``aiobt validate``: load tree files and report every error."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
from typing import Final

from ..check.validate import validate_file
from ._common import add_check_arguments, run_check

HELP: Final = "load tree files and report every error (file, line, column)"
DESCRIPTION: Final = (
    "Load every tree of each file against the registrations of --nodes (without it, the "
    "<TreeNodesModel> entries of the files) and report every error with its file, line and "
    "column. Exit status 1 when any file has an error."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_check_arguments(parser)


def run(args: argparse.Namespace) -> int:
    return run_check(args, validate_file, fail_on_warnings=False)
