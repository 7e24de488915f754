"""SqliteLogger: BT.CPP's schema and rows (golden run.db3, timestamps aside), every row kept
on close (BT.CPP's loses the queued ones), sessions, extra data, user statements."""

from __future__ import annotations

import contextlib
import sqlite3
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt import LoggerError, NodeStatus
from aiobt.loggers import SqliteLogger
from aiobt.testing import wrap_main
from tests.golden import GOLDEN, canonical_xml, probe_tree, run_probe

pytestmark = pytest.mark.anyio


def _query(path: Path, sql: str) -> list[tuple[Any, ...]]:
    # closing(): a connection's own `with` commits but does not close (a ResourceWarning
    # from Python 3.13 on).
    with contextlib.closing(sqlite3.connect(path)) as db:
        return db.execute(sql).fetchall()


def _schema(path: Path) -> list[tuple[Any, ...]]:
    return _query(path, "SELECT type, name, sql FROM sqlite_master ORDER BY name")


async def test_probe_database_matches_btcpp(tmp_path: Path) -> None:
    path = tmp_path / "run.db3"
    tree = probe_tree()
    with SqliteLogger(tree, path):
        await run_probe(tree)
    golden = GOLDEN / "run.db3"
    assert _schema(path) == _schema(golden)
    assert _query(path, "SELECT * FROM Nodes") == _query(golden, "SELECT * FROM Nodes")
    rows = "SELECT session_id, node_uid, state, extra_data, duration > 0 FROM Transitions"
    assert _query(path, rows) == _query(golden, rows)
    ((ours,),) = _query(path, "SELECT xml_tree FROM Definitions")
    ((theirs,),) = _query(golden, "SELECT xml_tree FROM Definitions")
    assert isinstance(ours, str) and isinstance(theirs, str)
    assert canonical_xml(ours) == canonical_xml(theirs)
    times = [t for (t,) in _query(path, "SELECT timestamp FROM Transitions ORDER BY rowid")]
    assert times == sorted(set(times))  # strictly increasing: the primary key


async def test_duration_is_the_running_time(tmp_path: Path) -> None:
    path = tmp_path / "run.db3"
    tree = probe_tree()
    with SqliteLogger(tree, path):
        await run_probe(tree)
    started = _query(path, "SELECT timestamp FROM Transitions WHERE node_uid = 3 AND state = 1")
    ended = _query(
        path, "SELECT timestamp, duration FROM Transitions WHERE node_uid = 3 AND state = 2"
    )
    assert [(end - start,) for (start,), (end, _) in zip(started, ended, strict=True)] == [
        (duration,) for _, duration in ended
    ]


async def test_every_row_is_kept_when_closed_at_once(tmp_path: Path) -> None:
    """BT.CPP 4.10 kept 1 row of 76 when destroyed right after the run."""
    path = tmp_path / "run.db3"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main("<Sequence>" + "<AlwaysSuccess/>" * 3000 + "</Sequence>")
    )
    logger = SqliteLogger(tree, path)
    await tree.tick_while_running()
    logger.close()
    assert _query(path, "SELECT COUNT(*) FROM Transitions") == [(2 * 3000 + 3,)]


async def test_sessions_are_replaced_or_appended(tmp_path: Path) -> None:
    path = tmp_path / "run.btdb"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    for append in (False, True, True):
        with SqliteLogger(tree, path, append=append) as logger:
            await tree.tick_while_running()
    assert logger.session_id == 3
    assert _query(path, "SELECT session_id, COUNT(*) FROM Transitions GROUP BY 1") == [
        (1, 2),
        (2, 2),
        (3, 2),
    ]
    with SqliteLogger(tree, path):
        pass
    assert _query(path, "SELECT session_id FROM Definitions") == [(4,)]
    assert _query(path, "SELECT COUNT(*) FROM Transitions") == [(0,)]


async def test_extra_data_is_taken_when_the_change_happens(tmp_path: Path) -> None:
    path = tmp_path / "run.db3"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<Sequence><AlwaysSuccess _skipIf="true"/><AlwaysFailure/></Sequence>')
    )

    def extra(timestamp: float, node: aiobt.TreeNode, prev: NodeStatus, status: NodeStatus) -> str:
        return f"{node.name}:{prev.name}>{status.name}:{node.status.name}"

    with SqliteLogger(tree, path, extra_callback=extra):
        await tree.tick_while_running()
    assert [data for (data,) in _query(path, "SELECT extra_data FROM Transitions")] == [
        "Sequence:IDLE>RUNNING:RUNNING",
        "AlwaysSuccess:IDLE>SKIPPED:IDLE",
        "AlwaysSuccess:SKIPPED>IDLE:IDLE",
        "AlwaysFailure:IDLE>FAILURE:FAILURE",
        "AlwaysFailure:FAILURE>IDLE:IDLE",
        "Sequence:RUNNING>FAILURE:FAILURE",
        "Sequence:FAILURE>IDLE:IDLE",
    ]
    assert [s for (s,) in _query(path, "SELECT state FROM Transitions")] == [1, 4, 0, 3, 0, 3, 0]


async def test_user_statements_run_after_the_rows_so_far(tmp_path: Path) -> None:
    path = tmp_path / "run.db3"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    with SqliteLogger(tree, path) as logger:
        await tree.tick_while_running()
        logger.execute("CREATE TABLE Seen AS SELECT COUNT(*) AS n FROM Transitions")
        with pytest.raises(LoggerError) as error:
            logger.execute("NOT SQL")
        assert str(error.value) == 'SqliteLogger: the statement failed: near "NOT": syntax error'
    assert _query(path, "SELECT n FROM Seen") == [(2,)]
    with pytest.raises(LoggerError) as closed:
        logger.execute("SELECT 1")
    assert str(closed.value) == f"SqliteLogger: '{path}' is closed"


def test_extension_must_be_db3_or_btdb(tmp_path: Path) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    with pytest.raises(LoggerError) as error:
        SqliteLogger(tree, tmp_path / "run.sqlite")
    assert str(error.value) == (
        "SqliteLogger: the file extension must be [.db3] or [.btdb] "
        f"(got '{tmp_path / 'run.sqlite'}')"
    )
    with pytest.raises(LoggerError) as error:
        SqliteLogger(tree, tmp_path / "no" / "run.db3")
    assert str(error.value) == (
        f"SqliteLogger: cannot use '{tmp_path / 'no' / 'run.db3'}': unable to open database file"
    )


async def test_a_failing_insert_is_reported_once_and_the_tick_goes_on(tmp_path: Path) -> None:
    path = tmp_path / "run.db3"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main("<Sequence><AlwaysSuccess/><AlwaysSuccess/></Sequence>")
    )
    logger = SqliteLogger(tree, path)
    await tree.tick_while_running()
    logger.execute(
        "CREATE TRIGGER refuse BEFORE INSERT ON Transitions "
        "BEGIN SELECT RAISE(ABORT, 'no more rows'); END"
    )
    assert await tree.tick_while_running() is NodeStatus.SUCCESS  # the tick does not fail
    with pytest.raises(LoggerError) as error:
        logger.flush()
    assert str(error.value) == f"SqliteLogger: cannot write '{path}': no more rows"
    logger.execute("DROP TRIGGER refuse")
    await tree.tick_while_running()
    logger.close()  # the error was reported: the rows after it are written again
    assert _query(path, "SELECT COUNT(*) FROM Transitions") == [(2 * 7,)]
