"""The rows the benchmarks print and write with ``--json PATH``: a list of ``{"name",
"aiobt", "peer", "peer_name", "unit", "ratio"}`` (``peer`` and ``ratio`` null when the peer,
behaviortreepy, is not importable), read by the cross-Python harness."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Mapping
from typing import Any

PEER_NAME = "BT.CPP 4.8.2"


def rows(
    ours: Mapping[str, float], theirs: Mapping[str, float] | None, unit: Callable[[str], str]
) -> list[dict[str, Any]]:
    """One row per measurement; ``unit(name)`` is the row's unit."""
    result = []
    for name, value in ours.items():
        peer = theirs.get(name) if theirs is not None else None
        result.append(
            {
                "name": name,
                "aiobt": value,
                "peer": peer,
                "peer_name": PEER_NAME,
                "unit": unit(name),
                "ratio": value / peer if peer else None,
            }
        )
    return result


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
        with open(path, "w", encoding="utf-8") as stream:
            json.dump(table, stream, indent=2)
