"""Every benchmark on every Python the package claims, in one run, with the peers beside it.

For each Python (the ``Programming Language :: Python :: 3.x`` classifiers of pyproject.toml,
found as CI finds them: pyenv's installs, then ``python3.x`` on PATH) this makes a
``.venv-bench-3.x`` with the ``bench`` and ``groot`` extras, runs each ``benchmarks/bench_*.py``
with ``--json``, and keeps the rows. behaviortreepy has wheels for CPython 3.11 only: on the
other Pythons the benchmarks report BT.CPP as absent, and this script takes BT.CPP's figure
from the 3.11 run of the same invocation (BT.CPP is C++; its leaves are Python callbacks run by
3.11), marking the row with ``peer_from``. The peers that exist everywhere (py_trees, bare
asyncio and trio tasks, a hand-written closure) are measured by each Python itself.

Writes ``benchmarks/results/latest.json`` (or ``--out``) and prints, per row, aiobt's figure
and ratio on each Python, then the Python with the lowest geometric mean of aiobt's figures.
``benchmarks/chart.py`` draws the chart of the README from that file.

Run: ``python benchmarks/run_all.py`` (``--pythons 3.11,3.12`` for a subset).
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = sorted(p for p in (ROOT / "benchmarks").glob("bench_*.py"))
#: The Python whose BT.CPP figures stand in for the Pythons behaviortreepy has no wheels for.
ORACLE_PYTHON = "3.11"
#: One benchmark script may run this long before the run is abandoned.
SCRIPT_TIMEOUT = 1800


def claimed_pythons() -> list[str]:
    text = (ROOT / "pyproject.toml").read_text()
    return re.findall(r'"Programming Language :: Python :: (3\.\d+)"', text)


def find_python(version: str) -> str | None:
    """The interpreter for ``version``, looked up as .ci/run does."""
    pyenv = Path.home() / ".pyenv" / "versions"
    candidates = sorted(
        pyenv.glob(f"{version}.*/bin/python"),
        key=lambda p: [int(part) for part in re.findall(r"\d+", p.parent.parent.name)],
        reverse=True,
    )
    for candidate in [*map(str, candidates), f"python{version}"]:
        try:
            subprocess.run([candidate, "-c", "import sys"], check=True, capture_output=True)
        except (OSError, subprocess.CalledProcessError):
            continue
        return candidate
    return None


def ensure_venv(version: str, interpreter: str) -> Path:
    venv = f".venv-bench-{version}"
    subprocess.run(
        [
            "make",
            "--no-print-directory",
            f"{venv}/.installed",
            f"VENV={venv}",
            f"PYTHON={interpreter}",
            "EXTRAS=bench,groot",
        ],
        cwd=ROOT,
        check=True,
    )
    return ROOT / venv / "bin" / "python"


def run_script(python: Path, script: Path) -> list[dict[str, Any]]:
    """The rows ``script`` writes with ``--json``; its table goes to our stdout as it runs."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "rows.json"
        subprocess.run(
            [str(python), str(script), "--json", str(out)],
            cwd=ROOT,
            check=True,
            timeout=SCRIPT_TIMEOUT,
        )
        rows: list[dict[str, Any]] = json.loads(out.read_text())
    return rows


def machine() -> dict[str, Any]:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.release()}",
    }


def fill_oracle(runs: dict[str, Any]) -> None:
    """Give the rows without BT.CPP (no wheels on their Python) the 3.11 run's BT.CPP figure."""
    oracle = runs.get(ORACLE_PYTHON)
    if oracle is None:
        return
    reference = {
        (bench, row["name"]): row
        for bench, rows in oracle["benches"].items()
        for row in rows
        if row.get("peer") is not None and "BT.CPP" in str(row.get("peer_name", ""))
    }
    for version, run in runs.items():
        if version == ORACLE_PYTHON:
            continue
        for bench, rows in run["benches"].items():
            for row in rows:
                source = reference.get((bench, row["name"]))
                if row.get("peer") is None and source is not None and row.get("aiobt"):
                    row["peer"] = source["peer"]
                    row["peer_name"] = source["peer_name"]
                    row["peer_from"] = ORACLE_PYTHON  # measured by that Python's run
                    row["ratio"] = row["aiobt"] / source["peer"]


def summary(runs: dict[str, Any]) -> str:
    versions = list(runs)
    lines = [f"{'row':<52} " + " ".join(f"{v:>17}" for v in versions)]
    names: dict[tuple[str, str], str] = {}
    for run in runs.values():
        for bench, rows in run["benches"].items():
            for row in rows:
                names.setdefault((bench, row["name"]), row.get("unit", ""))
    for (bench, name), unit in names.items():
        cells = []
        for version in versions:
            row = next(
                (r for r in runs[version]["benches"].get(bench, []) if r["name"] == name), None
            )
            if row is None or row.get("aiobt") is None:
                cells.append(f"{'-':>17}")
                continue
            ratio = f"{row['ratio']:.2f}x" if row.get("ratio") is not None else "-"
            cells.append(f"{row['aiobt']:>9.3g} {ratio:>7}")
        label = f"{bench.removeprefix('bench_')}: {name} [{unit}]"
        lines.append(f"{label[:52]:<52} " + " ".join(cells))
    lines.append("")
    lines.append(f"Python to pick (lowest geometric mean of aiobt's figures): {best_python(runs)}")
    return "\n".join(lines)


def best_python(runs: dict[str, Any]) -> str:
    """The Python with the lowest geometric mean of aiobt's figures over the rows all share."""
    per_version = {
        version: {
            (bench, row["name"]): row["aiobt"]
            for bench, rows in run["benches"].items()
            for row in rows
            if row.get("aiobt")
        }
        for version, run in runs.items()
    }
    shared = set.intersection(*(set(rows) for rows in per_version.values()))
    if not shared:
        return "none (no row measured on every Python)"
    means = {
        version: math.exp(sum(math.log(rows[key]) for key in shared) / len(shared))
        for version, rows in per_version.items()
    }
    best = min(means, key=means.__getitem__)
    others = ", ".join(f"{v} {means[v] / means[best]:.2f}x" for v in means if v != best)
    return f"{best} (the others, over {len(shared)} rows: {others})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pythons", help="comma-separated, e.g. 3.11,3.12 (default: claimed)")
    parser.add_argument("--benches", help="comma-separated script names, e.g. bench_tick")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/latest.json")
    args = parser.parse_args()

    versions = args.pythons.split(",") if args.pythons else claimed_pythons()
    scripts = [s for s in BENCHMARKS if not args.benches or s.stem in args.benches.split(",")]
    runs: dict[str, Any] = {}
    for version in versions:
        interpreter = find_python(version)
        if interpreter is None:
            sys.exit(f"run_all: Python {version} is not installed")
        python = ensure_venv(version, interpreter)
        full = subprocess.run(
            [str(python), "-c", "import platform; print(platform.python_version())"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        runs[version] = {"python": full, "benches": {}}
        for script in scripts:
            print(f"\n== Python {full}: {script.name}", flush=True)
            try:
                runs[version]["benches"][script.stem] = run_script(python, script)
            except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as exc:
                # The other scripts and Pythons still run; the failure is in the results.
                print(f"run_all: {script.name} failed on Python {full}: {exc}", flush=True)
                runs[version].setdefault("failed", []).append(script.stem)
    fill_oracle(runs)
    results = {
        "date": datetime.date.today().isoformat(),
        "machine": machine(),
        "runs": runs,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print()
    print(summary(runs))
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
