"""The README's performance chart (and tables) from ``benchmarks/run_all.py``'s results.

One bar per row and Python: aiobt's figure divided by its peer's, measured in the same run
(below 1 is faster than the peer). A row's aim, where issue 8 set one, is drawn as a tick.

Run: ``python benchmarks/chart.py [results.json] -o docs/images/performance.svg``;
``--markdown`` prints the tables for the README instead. Needs matplotlib (``pip install
matplotlib``), which nothing else in the project uses.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent

#: Issue 8's aims, as a ratio to the row's peer.
AIMS: dict[tuple[str, str], float] = {}


def ratio_rows(results: dict[str, Any]) -> list[tuple[str, str, dict[str, float]]]:
    """(bench, row, {python: ratio}) for every row that has a peer on some Python."""
    found: dict[tuple[str, str], dict[str, float]] = {}
    for version, run in results["runs"].items():
        for bench, rows in run["benches"].items():
            for row in rows:
                if row.get("ratio") is not None:
                    found.setdefault((bench, row["name"]), {})[version] = row["ratio"]
    return [(bench, name, ratios) for (bench, name), ratios in found.items()]


def draw(results: dict[str, Any], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = ratio_rows(results)
    versions = list(results["runs"])
    height = 0.8 / max(len(versions), 1)
    figure, axes = plt.subplots(figsize=(9, 0.45 * len(rows) * max(len(versions), 2) / 2 + 1.6))
    for index, version in enumerate(versions):
        positions = [
            row_index + (index - (len(versions) - 1) / 2) * height for row_index in range(len(rows))
        ]
        values = [ratios.get(version, 0.0) for _, _, ratios in rows]
        axes.barh(positions, values, height=height, label=f"Python {version}")
    for row_index, (bench, name, _) in enumerate(rows):
        aim = AIMS.get((bench, name))
        if aim is not None:
            axes.plot([aim, aim], [row_index - 0.45, row_index + 0.45], color="black", lw=2)
    axes.axvline(1.0, color="grey", lw=0.8, ls="--")
    axes.set_yticks(range(len(rows)))
    axes.set_yticklabels([f"{name} ({peer_of(results, b, name)})" for b, name, _ in rows])
    axes.invert_yaxis()
    axes.set_xscale("log")
    axes.set_xlabel("aiobt / peer, same run (lower is better; black tick: the aim)")
    machine = results["machine"]
    axes.set_title(
        f"aiobt against its peers, {results['date']}, {machine['cpu']}, {machine['cores']} cores",
        fontsize=10,
    )
    axes.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, metadata={"Date": None})


def peer_of(results: dict[str, Any], bench: str, name: str) -> str:
    for run in results["runs"].values():
        for row in run["benches"].get(bench, []):
            if row["name"] == name and row.get("peer_name"):
                return str(row["peer_name"]).split(" (in the")[0]
    return "?"


def markdown(results: dict[str, Any]) -> str:
    """One table per benchmark: a column of aiobt's figure (and ratio) per Python."""
    versions = list(results["runs"])
    benches: dict[str, dict[str, dict[str, dict[str, Any]]]] = {}
    for version, run in results["runs"].items():
        for bench, rows in run["benches"].items():
            for row in rows:
                benches.setdefault(bench, {}).setdefault(row["name"], {})[version] = row
    machine = results["machine"]
    parts = [f"Measured {results['date']} on {machine['cpu']}, {machine['cores']} cores."]
    for bench, rows in benches.items():
        parts.append(f"\n`benchmarks/{bench}.py`:\n")
        parts.append("| row | peer | " + " | ".join(f"{v}" for v in versions) + " |")
        parts.append("|---|---|" + "---|" * len(versions))
        for name, per_version in rows.items():
            first = next(iter(per_version.values()))
            peer = str(first.get("peer_name") or "").split(" (in the")[0] or "-"
            cells = []
            for version in versions:
                row = per_version.get(version)
                if row is None or row.get("aiobt") is None:
                    cells.append("-")
                    continue
                cell = f"{row['aiobt']:.3g} {row.get('unit', '')}".strip()
                if row.get("peer") is not None:
                    cell += f" vs {row['peer']:.3g} = **{row['ratio']:.2f}x**"
                cells.append(cell)
            parts.append(f"| {name} | {peer} | " + " | ".join(cells) + " |")
    return "\n".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "results", nargs="?", type=Path, default=ROOT / "benchmarks/results/latest.json"
    )
    parser.add_argument("-o", "--out", type=Path, default=ROOT / "docs/images/performance.svg")
    parser.add_argument("--markdown", action="store_true", help="print the README tables")
    args = parser.parse_args()
    results = json.loads(args.results.read_text())
    if args.markdown:
        print(markdown(results))
    else:
        draw(results, args.out)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
