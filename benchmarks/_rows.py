"""The rows the benchmarks print and write with ``--json PATH``: a list of ``{"name",
"aiobt", "peer", "peer_name", "unit", "ratio"}`` (``peer`` and ``ratio`` null when the peer,
behaviortreepy, is not importable), read by the cross-Python harness."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

PEER_NAME = "BT.CPP 4.8.2"


def row(
    name: str, aiobt: float, peer: float | None, peer_name: str | None, unit: str
) -> dict[str, Any]:
    """One row: ``ratio`` = aiobt / peer, null without a peer."""
    return {
        "name": name,
        "aiobt": aiobt,
        "peer": peer,
        "peer_name": peer_name,
        "unit": unit,
        "ratio": aiobt / peer if peer else None,
    }


def rows(
    ours: Mapping[str, float], theirs: Mapping[str, float] | None, unit: Callable[[str], str]
) -> list[dict[str, Any]]:
    """One row per measurement against BT.CPP; ``unit(name)`` is the row's unit."""
    return [
        row(name, value, theirs.get(name) if theirs is not None else None, PEER_NAME, unit(name))
        for name, value in ours.items()
    ]


def write_json(path: str | Path, table: list[dict[str, Any]]) -> None:
    """The rows as ``benchmarks/run_all.py`` reads them."""
    Path(path).write_text(json.dumps(table, indent=1) + "\n", encoding="utf-8")


def json_path(description: str) -> str | None:
    """The ``--json PATH`` of the command line, if given."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--json", metavar="PATH", help="write the rows as JSON to PATH")
    path: str | None = parser.parse_args().json
    return path


def report(title: str, table: list[dict[str, Any]], path: str | None) -> None:
    """Print the rows under ``title``, and write them to ``path`` as JSON when given."""
    print(title)
    print(f"{'row':<20} {'unit':>8} {'aiobt':>11} {'BT.CPP':>11} {'ratio':>7}")
    for row in table:
        peer = "n/a" if row["peer"] is None else f"{row['peer']:11.3f}"
        ratio = "n/a" if row["ratio"] is None else f"{row['ratio']:7.2f}"
        print(f"{row['name']:<20} {row['unit']:>8} {row['aiobt']:11.3f} {peer:>11} {ratio:>7}")
    if path:
        write_json(path, table)
