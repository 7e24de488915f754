"""``aiobt stats`` through its entry point: the counts and RUNNING times of a hand-made log
of a known run (a .btlog and a SQLite log), as a table and as JSON; skips and halts from
logs ``aiobt run`` wrote; a log cut mid-run; bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from aiobt.loggers.btlog import RECORD

from .conftest import NODES, run_aiobt
from .logs import CHANGES, write_btlog, write_sqlite

TABLE = """\
node         ID        running  success  failure  skipped  halted   total s    mean s     max s
Sequence::1  Sequence        2        0        1        0       1  1.750070  0.875035  1.500050
w            Wait            2        1        0        0       1  1.750000  0.875000  1.500000
c            IsDocked        0        0        1        0       0  0.000000  0.000000  0.000000
"""


@pytest.mark.parametrize(("suffix", "kind"), [(".btlog", "btlog"), (".db3", "sqlite")])
def test_stats_table(tmp_path: Path, suffix: str, kind: str) -> None:
    path = tmp_path / f"patrol{suffix}"
    log = write_btlog(path) if kind == "btlog" else write_sqlite(path)
    done = run_aiobt("stats", str(log))
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout == f"tree Patrol ({kind} {log})\n" + TABLE


def test_stats_json(tmp_path: Path) -> None:
    log = write_sqlite(tmp_path / "patrol.btdb", sessions=3)
    done = run_aiobt("stats", str(log), "--format", "json")
    assert (done.returncode, done.stderr) == (0, "")
    document = json.loads(done.stdout)
    assert (document["tree"], document["log"], document["kind"]) == ("Patrol", str(log), "sqlite")
    assert document["nodes"][1] == {
        "uid": 2,
        "path": "w",
        "id": "Wait",
        "kind": "Action",
        "running": 2,
        "success": 1,
        "failure": 0,
        "skipped": 0,
        "halted": 1,
        "running_time": {"total": 1.75, "mean": 0.875, "max": 1.5},
        "unfinished": False,
    }
    assert [(n["path"], n["kind"], n["failure"]) for n in document["nodes"]] == [
        ("Sequence::1", "", 1),
        ("w", "Action", 0),
        ("c", "Condition", 1),
    ]


def test_stats_of_a_log_cut_while_a_node_runs(tmp_path: Path) -> None:
    log = write_btlog(tmp_path / "cut.btlog")
    # Drop the last record and the end of the one before (w halted): w and the Sequence are
    # RUNNING when the log ends, their second period is not counted.
    log.write_bytes(log.read_bytes()[: -2 * RECORD.size + 4])
    assert CHANGES[-2][1:] == (2, CHANGES[4][2])  # the cut record: w RUNNING -> IDLE
    done = run_aiobt("stats", str(log))
    assert done.returncode == 0, done.stderr
    rows = done.stdout.splitlines()
    assert rows[2].split() == [
        "Sequence::1",
        "*",
        "Sequence",
        "2",
        "0",
        "1",
        "0",
        "0",
        "1.500050",
        "1.500050",
        "1.500050",
    ]
    assert rows[3].split() == [
        "w",
        "*",
        "Wait",
        "2",
        "1",
        "0",
        "0",
        "0",
        "1.500000",
        "1.500000",
        "1.500000",
    ]


def test_stats_counts_skips_of_a_run(tmp_path: Path) -> None:
    log = tmp_path / "skips.btlog"
    ran = run_aiobt(
        "run", "run.xml", "--nodes", NODES, "--tree", "Skips", "--quiet", "--log", str(log)
    )
    assert ran.returncode == 3, ran.stderr
    document = json.loads(run_aiobt("stats", str(log), "--format", "json").stdout)
    assert [(n["path"], n["skipped"], n["success"]) for n in document["nodes"]] == [
        ("AlwaysSuccess::1", 1, 0)
    ]


def test_stats_counts_the_successes_of_a_run(tmp_path: Path) -> None:
    log = tmp_path / "main.db3"
    assert (
        run_aiobt("run", "run.xml", "--nodes", NODES, "--quiet", "--log", str(log)).returncode == 0
    )
    document = json.loads(run_aiobt("stats", str(log), "--format", "json").stdout)
    counts = {n["path"]: (n["running"], n["success"], n["halted"]) for n in document["nodes"]}
    assert counts == {
        "Sequence::1": (1, 1, 0),
        "Script::2": (0, 1, 0),
        "Wait::3": (1, 1, 0),
        "Sub::4": (1, 1, 0),
        "Sub::4/Parallel::5": (1, 1, 0),
        "Sub::4/a": (1, 1, 0),
        "Sub::4/b": (1, 1, 0),
    }
    times = {n["path"]: n["running_time"] for n in document["nodes"]}
    # b ran longer than a (0.1 s vs 0.05 s of sleep); the Parallel as long as its last child.
    assert times["Sub::4/b"]["max"] > times["Sub::4/a"]["max"] > 0
    assert times["Sub::4/Parallel::5"]["max"] >= times["Sub::4/b"]["max"]


def test_stats_missing_log(tmp_path: Path) -> None:
    done = run_aiobt("stats", str(tmp_path / "none.db3"))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt stats: error: cannot read the log '{tmp_path / 'none.db3'}': "
        "No such file or directory\n"
    )


def test_stats_log_with_broken_tree_xml(tmp_path: Path) -> None:
    log = write_btlog(tmp_path / "bad.btlog")
    log.write_bytes(log.read_bytes().replace(b'_uid="2"', b'_uid="x"'))
    done = run_aiobt("stats", str(log))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt stats: error: '{log}': the tree XML of the log has a <Wait> without a valid "
        "_uid (line 4)\n"
    )


def test_stats_unknown_format(tmp_path: Path) -> None:
    done = run_aiobt("stats", "x.btlog", "--format", "csv")
    assert done.returncode == 2
    assert done.stderr.endswith(
        "aiobt stats: error: argument --format: invalid choice: 'csv' (choose from 'table', "
        "'json')\n"
    )
