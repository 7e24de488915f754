"""``aiobt replay`` through its entry point: a hand-made log of a known run (as a .btlog and
as a SQLite log) printed exactly, a log ``aiobt run`` wrote, the pace options, bad input."""

from __future__ import annotations

import contextlib
import re
import sqlite3
from pathlib import Path

import pytest

from .conftest import NODES, run_aiobt
from .logs import write_btlog, write_sqlite
from .test_cli_run_logs import MAIN_CHANGES

EXPECTED_LINES = """\
    0.000000 s  Sequence::1  IDLE -> RUNNING
    0.000010 s  w  IDLE -> RUNNING
    1.500010 s  w  RUNNING -> SUCCESS  (RUNNING 1.500000 s)
    1.500020 s  c  IDLE -> FAILURE
    1.500030 s  w  SUCCESS -> IDLE
    1.500040 s  c  FAILURE -> IDLE
    1.500050 s  Sequence::1  RUNNING -> FAILURE  (RUNNING 1.500050 s)
    1.500060 s  Sequence::1  FAILURE -> IDLE
    2.000000 s  Sequence::1  IDLE -> RUNNING
    2.000010 s  w  IDLE -> RUNNING
    2.250010 s  w  RUNNING -> IDLE  (RUNNING 0.250000 s)
    2.250020 s  Sequence::1  RUNNING -> IDLE  (RUNNING 0.250020 s)
"""


def test_replay_btlog_prints_every_change(tmp_path: Path) -> None:
    log = write_btlog(tmp_path / "patrol.btlog")
    done = run_aiobt("replay", str(log))
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout == (
        f"tree Patrol (btlog {log}): 12 transitions over 2.250020 s\n" + EXPECTED_LINES
    )


def test_replay_sqlite_log_prints_the_same_run(tmp_path: Path) -> None:
    log = write_sqlite(tmp_path / "patrol.db3", sessions=2)
    done = run_aiobt("replay", str(log))
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout == (
        f"tree Patrol (sqlite {log}): 12 transitions over 2.250020 s\n" + EXPECTED_LINES
    )
    first = run_aiobt("replay", str(log), "--session", "1", "--no-wait")
    assert first.stdout == done.stdout


def test_replay_speed_waits_and_prints_the_same(tmp_path: Path) -> None:
    log = write_btlog(tmp_path / "patrol.btlog")
    # 2.25 s of run at 100x: about 23 ms of waiting (its duration is not asserted).
    done = run_aiobt("replay", str(log), "--speed", "100")
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[1:] == EXPECTED_LINES.splitlines()


def test_replay_of_a_run_log(tmp_path: Path) -> None:
    log = tmp_path / "run.btlog"
    assert (
        run_aiobt("run", "run.xml", "--nodes", NODES, "--quiet", "--log", str(log)).returncode == 0
    )
    done = run_aiobt("replay", str(log))
    assert done.returncode == 0, done.stderr
    header, *lines = done.stdout.splitlines()
    assert re.fullmatch(
        rf"tree Main \(btlog {re.escape(str(log))}\): 20 transitions over \d\.\d{{6}} s", header
    )
    parsed = [
        re.fullmatch(r" *\d+\.\d{6} s  (\S+)  (\w+) -> (\w+)(  \(RUNNING \d+\.\d{6} s\))?", x)
        for x in lines
    ]
    assert all(parsed), lines
    assert [(m[1], m[3]) for m in parsed if m] == MAIN_CHANGES


def test_replay_missing_log(tmp_path: Path) -> None:
    done = run_aiobt("replay", str(tmp_path / "none.btlog"))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt replay: error: cannot read the log '{tmp_path / 'none.btlog'}': "
        "No such file or directory\n"
    )


def test_replay_not_a_log(tmp_path: Path) -> None:
    log = tmp_path / "notes.btlog"
    log.write_text("hello\n")
    done = run_aiobt("replay", str(log))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt replay: error: '{log}' is neither a .btlog (FileLogger2) nor a SQLite log "
        "(SqliteLogger)\n"
    )


def test_replay_cut_btlog(tmp_path: Path) -> None:
    log = write_btlog(tmp_path / "cut.btlog")
    log.write_bytes(log.read_bytes()[:40])
    done = run_aiobt("replay", str(log))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == f"aiobt replay: error: '{log}': the tree XML or the start time is cut\n"


def test_replay_btlog_with_an_unknown_status(tmp_path: Path) -> None:
    log = write_btlog(tmp_path / "bad.btlog")
    data = bytearray(log.read_bytes())
    data[-1] = 9
    log.write_bytes(bytes(data))
    done = run_aiobt("replay", str(log))
    assert done.returncode == 2
    assert done.stderr == f"aiobt replay: error: '{log}': a transition has the unknown status 9\n"


def test_replay_corrupt_sqlite_log(tmp_path: Path) -> None:
    log = write_sqlite(tmp_path / "cut.db3")
    log.write_bytes(log.read_bytes()[:100])
    done = run_aiobt("replay", str(log))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt replay: error: '{log}' is not a SqliteLogger log: database disk image is "
        "malformed\n"
    )


def test_replay_sqlite_database_of_something_else(tmp_path: Path) -> None:
    log = tmp_path / "other.db3"
    with contextlib.closing(sqlite3.connect(log)) as db:
        db.execute("CREATE TABLE t (x)")
        db.commit()
    done = run_aiobt("replay", str(log))
    assert done.returncode == 2
    assert done.stderr == (
        f"aiobt replay: error: '{log}' is not a SqliteLogger log: no such table: Definitions\n"
    )


def test_replay_unknown_session(tmp_path: Path) -> None:
    log = write_sqlite(tmp_path / "patrol.db3", sessions=2)
    done = run_aiobt("replay", str(log), "--session", "7")
    assert done.returncode == 2
    assert done.stderr == f"aiobt replay: error: '{log}': no session 7 (its sessions: 1, 2)\n"


@pytest.mark.parametrize("speed", ["0", "-1", "nan"])
def test_replay_speed_must_be_positive(tmp_path: Path, speed: str) -> None:
    log = write_btlog(tmp_path / "patrol.btlog")
    done = run_aiobt("replay", str(log), "--speed", speed)
    assert done.returncode == 2
    assert done.stderr == (
        f"aiobt replay: error: --speed must be a positive number (got {float(speed)})\n"
    )


def test_replay_speed_and_no_wait_exclude_each_other(tmp_path: Path) -> None:
    done = run_aiobt("replay", "x.btlog", "--speed", "2", "--no-wait")
    assert done.returncode == 2
    assert done.stderr.endswith(
        "aiobt replay: error: argument --no-wait: not allowed with argument --speed\n"
    )
