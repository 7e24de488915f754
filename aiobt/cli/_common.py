"""What the subcommands share: exit statuses, ``--nodes module:function``, printing
diagnostics."""

from __future__ import annotations

__all__ = (
    "EXIT_ERROR",
    "EXIT_FAILURE",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_SKIPPED",
    "EXIT_USAGE",
    "CommandError",
    "add_check_arguments",
    "add_nodes_argument",
    "load_setup",
    "new_factory",
    "print_diagnostics",
    "run_check",
    "summary",
    "write_output",
)

import argparse
import importlib
import importlib.util
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Final, TextIO

from ..check.diagnostics import Diagnostic, format_github, format_json, format_text
from ..errors import BehaviorTreeError
from ..factory import BehaviorTreeFactory

EXIT_OK: Final = 0
EXIT_FAILURE: Final = 1
EXIT_USAGE: Final = 2
EXIT_SKIPPED: Final = 3
EXIT_ERROR: Final = 4
EXIT_INTERRUPTED: Final = 130

#: What ``--nodes`` names: a function that registers nodes on the factory it is given.
Setup = Callable[[BehaviorTreeFactory], object]


class CommandError(Exception):
    """Bad command line or input: printed as ``aiobt CMD: error: ...``, exit status 2."""


def add_nodes_argument(parser: argparse.ArgumentParser, *, required: bool = False) -> None:
    parser.add_argument(
        "--nodes",
        action="append",
        default=[],
        required=required,
        metavar="MODULE:FUNCTION",
        help="a function that registers your nodes: it is called with the factory "
        "(e.g. robot.nodes:register, or path/to/nodes.py:register); may be repeated",
    )


def _import(spec: str, module_name: str) -> object:
    if module_name.endswith(".py") or os.sep in module_name or "/" in module_name:
        path = Path(module_name)
        if not path.is_file():
            raise CommandError(f"--nodes {spec!r}: no such file: {module_name}")
        name = f"_aiobt_nodes_{abs(hash(str(path.resolve())))}"
        loader_spec = importlib.util.spec_from_file_location(name, path)
        if loader_spec is None or loader_spec.loader is None:  # pragma: no cover - .py files load
            raise CommandError(f"--nodes {spec!r}: cannot load {module_name}")
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception as error:
            raise CommandError(
                f"--nodes {spec!r}: {module_name} raised {type(error).__name__}: {error}"
            ) from error
        return module
    # Like `python -m`: modules of the current directory can be named.
    if "" not in sys.path and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        return importlib.import_module(module_name)
    except ImportError as error:
        raise CommandError(f"--nodes {spec!r}: cannot import {module_name!r}: {error}") from error
    except Exception as error:
        raise CommandError(
            f"--nodes {spec!r}: importing {module_name!r} raised {type(error).__name__}: {error}"
        ) from error


def _function(spec: str) -> Callable[[BehaviorTreeFactory], object]:
    module_name, colon, attribute = spec.rpartition(":")
    if not colon or not module_name or not attribute:
        raise CommandError(f"--nodes {spec!r}: expected MODULE:FUNCTION, e.g. robot.nodes:register")
    module = _import(spec, module_name)
    function = getattr(module, attribute, None)
    if function is None:
        raise CommandError(f"--nodes {spec!r}: {module_name!r} has no attribute {attribute!r}")
    if not callable(function):
        raise CommandError(f"--nodes {spec!r}: {attribute!r} is not a function")
    return function  # type: ignore[no-any-return]


def load_setup(specs: Sequence[str]) -> Setup | None:
    """The functions ``--nodes`` names, as one setup; ``None`` when none is named.

    Raises:
        CommandError: a module that does not import, a missing or uncallable function.
    """
    functions = [(spec, _function(spec)) for spec in specs]
    if not functions:
        return None

    def setup(factory: BehaviorTreeFactory) -> None:
        spec = ""
        try:
            for spec, function in functions:  # noqa: B007 - spec names the failing one
                function(factory)
        except (BehaviorTreeError, TypeError, ValueError) as error:
            raise CommandError(
                f"--nodes {spec!r} raised {type(error).__name__}: {error}"
            ) from error

    return setup


def new_factory(specs: Sequence[str]) -> tuple[BehaviorTreeFactory, bool]:
    """A factory with the nodes ``--nodes`` registers, and whether any ``--nodes`` was given.

    Raises:
        CommandError: as :func:`load_setup`, or a registration function that fails.
    """
    setup = load_setup(specs)
    factory = BehaviorTreeFactory()
    if setup is not None:
        setup(factory)
    return factory, setup is not None


def print_diagnostics(
    diagnostics: Sequence[Diagnostic], output_format: str, stream: TextIO | None = None
) -> None:
    """Write the diagnostics in ``text``, ``json`` or ``github`` form."""
    out = stream if stream is not None else sys.stdout
    if output_format == "json":
        out.write(format_json(diagnostics) + "\n")
        return
    form = format_github if output_format == "github" else format_text
    for diagnostic in diagnostics:
        out.write(form(diagnostic) + "\n")


def add_check_arguments(parser: argparse.ArgumentParser) -> None:
    """FILES, ``--nodes`` and ``--format``: the arguments of validate and lint."""
    parser.add_argument("files", nargs="+", metavar="FILE", help="BT.CPP 4 XML files")
    add_nodes_argument(parser)
    parser.add_argument(
        "--format",
        choices=("text", "json", "github"),
        default="text",
        help="text (file, line, column and a caret), json (an array, for CI tools) or "
        "github (workflow annotations)",
    )


def summary(diagnostics: Sequence[Diagnostic], files: int) -> str:
    """``2 errors, 1 warning in 3 files`` (or ``3 files: no problems``)."""
    errors = sum(1 for d in diagnostics if d.severity == "error")
    warnings = len(diagnostics) - errors
    noun = "file" if files == 1 else "files"
    if not diagnostics:
        return f"{files} {noun}: no problems"
    parts = []
    if errors:
        parts.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        parts.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    return f"{', '.join(parts)} in {files} {noun}"


def run_check(
    args: argparse.Namespace,
    check: Callable[[str, Setup | None], list[Diagnostic]],
    *,
    fail_on_warnings: bool,
) -> int:
    """Check every file, print what was found (and a summary on stderr for text) and return
    the exit status: 1 on an error, or on any warning when ``fail_on_warnings``."""
    setup = load_setup(args.nodes)
    found = [d for path in args.files for d in check(path, setup)]
    print_diagnostics(found, args.format)
    if args.format == "text":
        print(summary(found, len(args.files)), file=sys.stderr)
    failed = found if fail_on_warnings else [d for d in found if d.severity == "error"]
    return EXIT_FAILURE if failed else EXIT_OK


def write_output(text: str, output: str | None) -> None:
    """Write ``text`` to the file ``output``, or to stdout when it is ``None``.

    Raises:
        CommandError: the file cannot be written.
    """
    if output is None:
        sys.stdout.write(text)
        return
    try:
        Path(output).write_text(text, encoding="utf-8")
    except OSError as error:
        raise CommandError(f"cannot write {output}: {error.strerror}") from None
