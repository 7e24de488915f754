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

_C10K = "10,000 coroutine actions awaiting"
#: The rows of the chart and of the README's table: (benchmark, row, issue 8's aim as a ratio
#: to the row's peer, or None where the issue set none or an absolute one).
HEADLINE: tuple[tuple[str, str, float | None], ...] = (
    ("bench_create", "create_tree/49", 1.0),
    ("bench_create", "from_text/10k/seen", 1.0),
    ("bench_create", "from_text/10k", None),
    ("bench_tick", "wide", 0.8),
    ("bench_tick", "deep", 1.0),
    ("bench_tick", "leaf", 1.0),
    ("bench_script", "script inc: vs a closure over Blackboard get/set", 1.5),
    ("bench_script", "script cond: vs a closure over Blackboard get/set", 1.5),
    ("bench_script", "script tern: vs a closure over Blackboard get/set", 1.5),
    ("bench_script", "script inc: vs a closure over a dict", None),
    ("bench_concurrency", f"asyncio: {_C10K} asyncio.sleep(0.01), wall", 1.2),
    ("bench_concurrency", f"asyncio: {_C10K} anyio.sleep(0.01), wall", 1.2),
    ("bench_concurrency", f"trio: {_C10K} trio.sleep(0.01), wall", 1.2),
    ("bench_concurrency", f"trio: {_C10K} anyio.sleep(0.01), wall", 1.2),
    ("bench_concurrency", "asyncio: 10,000 <Sleep msec=10/>, wall", None),
    ("bench_scale", "scale/build/plan", None),
    ("bench_scale", "scale/tick", None),
    ("bench_scale", "scale/halt", None),
    ("bench_scale", "scale/memory", None),
)
#: Aims that are not ratios.
ABSOLUTE_AIMS: dict[tuple[str, str], str] = {
    ("bench_concurrency", "asyncio: 10,000 <Sleep msec=10/>, wall"): "< 32 ms",
    ("bench_scale", "scale/memory"): "reported",
}
AIMS: dict[tuple[str, str], float] = {
    (bench, name): aim for bench, name, aim in HEADLINE if aim is not None
}


def ratio_rows(results: dict[str, Any]) -> list[tuple[str, str, dict[str, float]]]:
    """(bench, row, {python: ratio}) for the headline rows that have a peer on some Python."""
    found: dict[tuple[str, str], dict[str, float]] = {}
    for version, run in results["runs"].items():
        for bench, rows in run["benches"].items():
            for row in rows:
                if row.get("ratio") is not None:
                    found.setdefault((bench, row["name"]), {})[version] = row["ratio"]
    return [
        (bench, name, found[bench, name]) for bench, name, _ in HEADLINE if (bench, name) in found
    ]


def draw(results: dict[str, Any], out: Path) -> None:
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = ratio_rows(results)
    versions = list(results["runs"])
    height = 0.8 / max(len(versions), 1)
    figure, axes = plt.subplots(figsize=(12, 0.62 * len(rows) + 1.8))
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
    axes.set_yticklabels([_label(b, name, peer_of(results, b, name)) for b, name, _ in rows])
    axes.invert_yaxis()
    axes.set_xscale("log")
    ticks = [0.25, 0.5, 1, 2, 4, 8]
    axes.set_xticks(ticks, [f"{tick:g}x" for tick in ticks])
    axes.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes.set_xlabel("aiobt / peer, same run (lower is better; black tick: the aim)")
    machine = results["machine"]
    axes.set_title(
        f"aiobt against its peers in the same run, {results['date']}\n"
        f"{machine['cpu']}, {machine['cores']} cores, {machine['system']}",
        fontsize=10,
    )
    axes.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, metadata={"Date": None})


def _label(bench: str, name: str, peer: str) -> str:
    short = name.replace(_C10K, "10k coroutines on").replace(", wall", "")
    short = short.replace("vs a closure over Blackboard get/set", "").rstrip(": ")
    return f"{bench.removeprefix('bench_')}: {short}\nvs {peer}"


def peer_of(results: dict[str, Any], bench: str, name: str) -> str:
    for run in results["runs"].values():
        for row in run["benches"].get(bench, []):
            if row["name"] == name and row.get("peer_name"):
                return str(row["peer_name"])
    return "?"


def markdown(results: dict[str, Any], everything: bool = False) -> str:
    """One table per benchmark, a column of aiobt's figure (and ratio) per Python: the
    headline rows, or ``everything``."""
    versions = list(results["runs"])
    benches: dict[str, dict[str, dict[str, dict[str, Any]]]] = {}
    wanted = {(bench, name) for bench, name, _ in HEADLINE}
    for version, run in results["runs"].items():
        for bench, rows in run["benches"].items():
            for row in rows:
                if everything or (bench, row["name"]) in wanted:
                    benches.setdefault(bench, {}).setdefault(row["name"], {})[version] = row
    machine = results["machine"]
    parts = [f"Measured {results['date']} on {machine['cpu']}, {machine['cores']} cores."]
    for bench, rows in benches.items():
        parts.append(f"\n`benchmarks/{bench}.py`:\n")
        parts.append("| row | peer | aim | " + " | ".join(f"{v}" for v in versions) + " |")
        parts.append("|---|---|---|" + "---|" * len(versions))
        for name, per_version in rows.items():
            first = next(iter(per_version.values()))
            peer = str(first.get("peer_name") or "-")
            cells = []
            for version in versions:
                row = per_version.get(version)
                if row is None or row.get("aiobt") is None:
                    cells.append("-")
                    continue
                cell = _quantity(row["aiobt"], row.get("unit", ""))
                if row.get("peer") is not None:
                    cell += f" vs {_quantity(row['peer'], row.get('unit', ''))}"
                    cell += f" = **{row['ratio']:.2f}x**"
                cells.append(cell)
            aim = AIMS.get((bench, name))
            aim_text = f"≤ {aim:g}x" if aim is not None else ABSOLUTE_AIMS.get((bench, name), "")
            parts.append(f"| {name} | {peer} | {aim_text} | " + " | ".join(cells) + " |")
    return "\n".join(parts)


def _quantity(value: float, unit: str) -> str:
    """``value`` in ``unit``, in ms past 10,000 µs (a table cell people read)."""
    if unit == "µs" and value >= 10_000:
        return f"{value / 1000:.3g} ms"
    return f"{value:.3g} {unit}".strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "results", nargs="?", type=Path, default=ROOT / "benchmarks/results/latest.json"
    )
    parser.add_argument("-o", "--out", type=Path, default=ROOT / "docs/images/performance.svg")
    parser.add_argument("--markdown", action="store_true", help="print the README tables")
    parser.add_argument("--all", action="store_true", help="with --markdown: every row")
    args = parser.parse_args()
    results = json.loads(args.results.read_text())
    if args.markdown:
        print(markdown(results, everything=args.all))
    else:
        draw(results, args.out)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
