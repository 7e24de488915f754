"""``aiobt lint``: what loads but is likely wrong."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
from typing import Final

from ..check.diagnostics import Diagnostic
from ..check.lint import RULES, lint_file
from ._common import CommandError, Setup, add_check_arguments, run_check

HELP: Final = "report what loads but is likely wrong"
DESCRIPTION: Final = (
    "Report the load errors of each file (as validate) and what loads but is likely wrong. "
    f"Rules: {', '.join(RULES)}. Exit status 1 when anything is reported."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_check_arguments(parser)
    parser.add_argument(
        "--disable",
        action="append",
        default=[],
        metavar="RULE[,RULE]",
        help="rules not to check (may be repeated)",
    )


def run(args: argparse.Namespace) -> int:
    disabled = {rule.strip() for item in args.disable for rule in item.split(",") if rule.strip()}
    unknown = sorted(disabled - set(RULES))
    if unknown:
        raise CommandError(f"unknown rule(s) {', '.join(unknown)}; the rules: {', '.join(RULES)}")

    def check(path: str, setup: Setup | None) -> list[Diagnostic]:
        return lint_file(path, setup, disabled)

    return run_check(args, check, fail_on_warnings=True)
