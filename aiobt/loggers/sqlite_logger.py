"""SqliteLogger: every transition of a tree in a SQLite database with BT.CPP's schema
(src/loggers/bt_sqlite_logger.cpp); Groot2 replays it.

::

    CREATE TABLE Transitions (timestamp INTEGER PRIMARY KEY NOT NULL,  -- µs since the epoch
                              session_id INTEGER NOT NULL, node_uid INTEGER NOT NULL,
                              duration INTEGER,  -- µs RUNNING, on the change that ends it
                              state INTEGER NOT NULL,  -- the new status, 0..4
                              extra_data VARCHAR);
    CREATE TABLE Nodes (session_id INTEGER NOT NULL, fullpath VARCHAR,
                        node_uid INTEGER NOT NULL);
    CREATE TABLE Definitions (session_id INTEGER PRIMARY KEY AUTOINCREMENT,
                              date TEXT NOT NULL, xml_tree TEXT NOT NULL);

One ``Definitions`` row per logger (a session), one ``Nodes`` row per node, one
``Transitions`` row per status change. ``timestamp`` is strictly increasing (it is the
primary key): a change in the same microsecond as the previous one gets the next one.

Differs from BT.CPP: every row is kept when the logger is closed (BT.CPP's writer thread
drops the rows still queued), rows are inserted in one transaction per batch (BT.CPP: one
autocommitted INSERT per row), a skipped node is logged (SKIPPED then IDLE), and the
duration of a RUNNING period whose start the logger did not see is 0 (BT.CPP: the absolute
timestamp). The changes of one tick share its timestamp (see ``aiobt.observers.batch``), so
they get consecutive microseconds from it.
"""

from __future__ import annotations

__all__ = ("ExtraCallback", "SqliteLogger")

import sqlite3
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final

from ..errors import LoggerError
from ..observers._segments import Batch, Pattern, Periods
from ..observers.batch import FLUSH_INTERVAL, BatchLogger, Transition
from ..status import NodeStatus
from ..xml.writer import write_tree_to_xml
from ._sqlite_writer import DURATION_SHIFT, UID_SHIFT, Row, Run, SqliteWriter

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: ``extra(timestamp, node, prev_status, status) -> str``: the ``extra_data`` of a row.
ExtraCallback = Callable[[float, "TreeNode", NodeStatus, NodeStatus], str]

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
_RUNNING: Final = int(RUNNING)
_IDLE: Final = int(IDLE)

_SCHEMA: Final = (
    "CREATE TABLE IF NOT EXISTS Transitions ("
    "timestamp  INTEGER PRIMARY KEY NOT NULL, "
    "session_id INTEGER NOT NULL, "
    "node_uid   INTEGER NOT NULL, "
    "duration   INTEGER, "
    "state      INTEGER NOT NULL,"
    "extra_data VARCHAR );",
    "CREATE TABLE IF NOT EXISTS Nodes ("
    "session_id INTEGER NOT NULL, "
    "fullpath   VARCHAR, "
    "node_uid   INTEGER NOT NULL );",
    "CREATE TABLE IF NOT EXISTS Definitions ("
    "session_id INTEGER PRIMARY KEY AUTOINCREMENT, "
    "date       TEXT NOT NULL,"
    "xml_tree   TEXT NOT NULL);",
)
#: Texts kept per pattern for the durations its outer RUNNING periods had (they repeat).
_TEXTS_PER_PATTERN: Final = 16
#: Rows gathered before they go to the writer (or at the batch interval, flush or close):
#: each statement the writer runs costs it a wait for the GIL, so not too small ones.
_ROWS_PER_PUT: Final = 1 << 16


class _Rows:
    """What one pattern makes of rows: the packed values (see ``_sqlite_writer``), with the
    durations of the RUNNING periods inside the pattern (its rows are 1 µs apart); the
    periods that cross its edges depend on the times, and on what came before."""

    __slots__ = ("opened", "outer", "text", "values", "variants")

    def __init__(self, pattern: Pattern, table: Mapping[int, int], uids: Sequence[int]) -> None:
        values = list(map(table.__getitem__, pattern.codes))
        periods = Periods(pattern, uids, _starts_from_idle, pops=False)
        for end, start in periods.inner.items():
            values[end] += (end - start) << DURATION_SHIFT
        self.values = values
        self.text = ",".join(map(str, values))
        self.outer = periods.outer
        #: ``(uids, positions)`` of the last start of each node that started.
        self.opened = (list(periods.opened), list(periods.opened.values()))
        #: durations of the outer ends -> the text with them.
        self.variants: dict[tuple[int, ...], str] = {}

    def text_with(self, durations: tuple[int, ...]) -> str:
        text = self.variants.get(durations)
        if text is None:
            values = self.values.copy()
            for (k, _), duration in zip(self.outer, durations, strict=True):
                values[k] += duration << DURATION_SHIFT
            text = ",".join(map(str, values))
            if len(self.variants) < _TEXTS_PER_PATTERN:
                self.variants[durations] = text
        return text


def _starts_from_idle(prev: int, status: int) -> bool:
    """BT.CPP's rule: a RUNNING period starts with IDLE -> RUNNING."""
    return prev == _IDLE and status == _RUNNING


def _value(node: TreeNode, prev: NodeStatus, status: NodeStatus) -> int:
    return node.uid << UID_SHIFT | status


class SqliteLogger(BatchLogger):
    """Log every status change of ``tree`` to the SQLite file ``filepath``.

    Rows are written by a thread of the logger, one transaction per batch; ``flush()``
    waits until every row so far is committed, ``close()`` until all are. When the tree
    changes faster than SQLite can insert (about 0.3 µs a row), the tick waits for the
    writer once a million rows are queued, rather than queueing without limit.

    Args:
        tree: the tree to log.
        filepath: the database (extension ``.db3`` or ``.btdb``); created if missing.
        append: keep the sessions already in the file (by default they are deleted).
        extra_callback: called on each change, when it happens, for the row's
            ``extra_data`` (BT.CPP ``setAdditionalCallback``); this makes the logger observe
            each change one by one instead of in batches.

    Raises:
        LoggerError: the extension is wrong, or the database cannot be opened or written.
    """

    def __init__(
        self,
        tree: Tree,
        filepath: str | Path,
        *,
        append: bool = False,
        extra_callback: ExtraCallback | None = None,
    ) -> None:
        path = Path(filepath)
        if path.suffix not in (".db3", ".btdb"):
            raise LoggerError(
                f"SqliteLogger: the file extension must be [.db3] or [.btdb] (got '{filepath}')"
            )
        self.path = path
        self.extra_callback = extra_callback
        try:
            self._db = sqlite3.connect(path, check_same_thread=False, isolation_level=None)
            self.session_id = self._prepare(tree, append)
        except sqlite3.Error as exc:
            raise LoggerError(f"SqliteLogger: cannot use '{filepath}': {exc}") from None
        self._last_timestamp = 0
        #: uid -> when its current RUNNING period started (µs).
        self._started: dict[int, int] = {}
        #: Runs of rows not given to the writer yet: ``(first timestamp, values' texts)``.
        self._runs: list[tuple[int, list[str]]] = []
        self._run_rows = 0
        self._last_put = 0.0
        self._writer = SqliteWriter(self._db, self.session_id, f"aiobt SqliteLogger {path.name}")
        super().__init__(tree, batched=extra_callback is None)

    def _prepare(self, tree: Tree, append: bool) -> int:
        db = self._db
        for statement in _SCHEMA:
            db.execute(statement)
        db.execute("BEGIN")
        if not append:
            db.execute("DELETE from Transitions;")
            db.execute("DELETE from Definitions;")
            db.execute("DELETE from Nodes;")
        db.execute(
            "INSERT into Definitions (date, xml_tree) VALUES (datetime('now','localtime'),?);",
            (write_tree_to_xml(tree, True, True),),
        )
        (session_id,) = db.execute("SELECT MAX(session_id) FROM Definitions LIMIT 1;").fetchone()
        db.executemany(
            "INSERT INTO Nodes VALUES (?, ?, ?)",
            [
                (session_id, node.full_path, node.uid)
                for info in tree.subtrees
                for node in info.nodes
            ],
        )
        db.execute("COMMIT")
        return int(session_id)

    # -- the tick side --------------------------------------------------------------------------
    def _consume_batch(self, batch: Batch) -> None:
        table = self._recorder.table(_value, _value)
        uids = batch.uids

        def rows_of(pattern: Pattern) -> _Rows:
            return _Rows(pattern, table, uids)

        last = self._last_timestamp
        started = self._started
        runs = self._runs
        for pattern, time in batch.segments:
            now = int(time * 1e6)
            # The primary key: strictly increasing, the changes of a segment one µs apart.
            first = now if now > last else last + 1
            rows = pattern.derive(_Rows, rows_of)
            text = rows.text
            if rows.outer:  # RUNNING periods that started before this segment
                durations = [
                    0 if (start := started.get(uid)) is None else first + k - start
                    for k, uid in rows.outer
                ]
                if any(durations):
                    text = rows.text_with(tuple(durations))
            uids_started, positions = rows.opened
            if uids_started:
                started.update(zip(uids_started, map(first.__add__, positions), strict=True))
            if runs and first == last + 1:
                runs[-1][1].append(text)
            else:
                runs.append((first, [text]))
            last = first + len(pattern) - 1
        self._last_timestamp = last
        self._run_rows += len(batch)
        if self._run_rows >= _ROWS_PER_PUT or batch.last_time - self._last_put >= FLUSH_INTERVAL:
            self._last_put = batch.last_time
            self._put_runs()

    def _put_runs(self) -> None:
        if self._runs:
            payload: list[Run] = [(first, f"[{','.join(texts)}]") for first, texts in self._runs]
            self._writer.put_runs(payload, self._run_rows)
            self._runs = []
            self._run_rows = 0

    def consume(self, transitions: Sequence[Transition]) -> None:
        """Each transition as it comes (the unbatched logger; ``_consume_batch`` does the
        same faster)."""
        rows: list[Row] = []
        append = rows.append
        last = self._last_timestamp
        started = self._started
        session = self.session_id
        extra = self.extra_callback
        for timestamp, node, prev, status in transitions:
            now = int(timestamp * 1e6)
            last = now if now > last else last + 1
            duration = 0
            if prev is RUNNING:
                if status is not RUNNING:
                    start = started.get(node.uid)
                    duration = 0 if start is None else last - start
            elif prev is IDLE and status is RUNNING:
                started[node.uid] = last
            data = "" if extra is None else extra(timestamp, node, prev, status)
            append((last, session, node.uid, duration, int(status), data))
        self._last_timestamp = last
        if rows:
            self._writer.put_rows(rows)

    # -- the output ---------------------------------------------------------------------------
    def _raise_writer_error(self) -> None:
        error = self._writer.error
        if error is not None:
            self._writer.error = None
            raise LoggerError(f"SqliteLogger: cannot write '{self.path}': {error}") from error

    def _flush_output(self) -> None:
        self._put_runs()
        self._writer.flush()
        self._raise_writer_error()

    def _close_output(self) -> None:
        self._put_runs()
        self._writer.close()
        try:
            if self._writer.error is None:
                self._db.execute("PRAGMA optimize;")
        except sqlite3.Error as exc:
            self._writer.error = exc
        finally:
            self._db.close()
        self._raise_writer_error()

    def execute(self, statement: str) -> None:
        """Run an SQL statement of yours on the database, after the rows so far
        (BT.CPP ``execSqlStatement``).

        Raises:
            LoggerError: the statement failed, or the logger is closed.
        """
        if self.closed:
            raise LoggerError(f"SqliteLogger: '{self.path}' is closed")
        self.flush()
        try:
            self._db.execute(statement)
        except sqlite3.Error as exc:
            raise LoggerError(f"SqliteLogger: the statement failed: {exc}") from None

    def __repr__(self) -> str:
        return f"<SqliteLogger {str(self.path)!r} session {self.session_id}>"
