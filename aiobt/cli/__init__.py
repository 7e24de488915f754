"""The ``aiobt`` command: one module per subcommand, each with ``HELP``, ``add_arguments``
and ``run`` (a new command is a new module named in ``COMMANDS``).

Exit statuses (every command): 0 success; 1 the check found problems, or the tree ended in
FAILURE; 2 bad command line or input (a file that does not load for ``run`` and ``render``,
a ``--nodes`` module that does not import); 3 the tree ended SKIPPED; 4 an exception escaped
a node while ticking; 130 interrupted.
"""

from __future__ import annotations

__all__ = ("COMMANDS", "build_parser", "main")

import argparse
import importlib
import os
import sys
from collections.abc import Sequence
from typing import Final

from ._common import EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, CommandError

#: The subcommands, in the order ``aiobt --help`` lists them; each is ``aiobt.cli.<name>``.
COMMANDS: Final = ("validate", "lint", "model", "render", "run", "replay", "stats")

_EPILOG: Final = (
    "exit status: 0 success; 1 problems found, or the tree ended in FAILURE; 2 bad command "
    "line or input; 3 the tree ended SKIPPED; 4 an exception escaped a node; 130 interrupted"
)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand."""
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="aiobt",
        description="Check, draw and run BehaviorTree.CPP 4 XML trees with aiobt.",
        epilog=_EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"aiobt {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        module = importlib.import_module(f"{__name__}.{name}")
        sub = commands.add_parser(
            name, help=module.HELP, description=module.DESCRIPTION, epilog=_EPILOG
        )
        module.add_arguments(sub)
        sub.set_defaults(handler=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (``sys.argv[1:]`` by default); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status: int = args.handler(args)
    except CommandError as error:
        print(f"aiobt {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"aiobt {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (`aiobt replay run.btlog | head`): not an error of ours.
        # Python flushes stdout again at exit; point it at /dev/null so that flush is quiet.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_OK
    return status
