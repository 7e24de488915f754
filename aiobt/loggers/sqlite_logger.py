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
timestamp).
"""

from __future__ import annotations

__all__ = ("ExtraCallback", "SqliteLogger")

import queue
import sqlite3
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final

from ..errors import LoggerError
from ..observers.batch import BatchLogger, Transition
from ..status import NodeStatus
from ..xml.writer import write_tree_to_xml

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: ``extra(timestamp, node, prev_status, status) -> str``: the ``extra_data`` of a row.
ExtraCallback = Callable[[float, "TreeNode", NodeStatus, NodeStatus], str]
Row = tuple[int, int, int, int, int, str]

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING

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
_INSERT: Final = "INSERT INTO Transitions VALUES (?, ?, ?, ?, ?, ?)"
#: Batches (about ``BATCH_SIZE`` rows each) queued for the writer thread at most.
_QUEUED_BATCHES: Final = 64


class _Flushed:
    """Put in the queue by ``flush()``: set once the rows before it are committed."""

    def __init__(self) -> None:
        self.done = threading.Event()


_STOP: Final = object()


class SqliteLogger(BatchLogger):
    """Log every status change of ``tree`` to the SQLite file ``filepath``.

    Rows are written by a thread of the logger, one transaction per batch; ``flush()``
    waits until every row so far is committed, ``close()`` until all are. When the tree
    changes faster than SQLite can insert (about a microsecond per row), the tick waits for
    the writer once 64 batches are queued, rather than queueing without limit.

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
        # Bounded: a tree that changes faster than SQLite inserts (a wide tree ticked in a
        # loop) waits for the writer instead of queueing without limit.
        self._queue: queue.Queue[list[Row] | _Flushed | object] = queue.Queue(_QUEUED_BATCHES)
        self._writer_error: BaseException | None = None
        self._writer = threading.Thread(
            target=self._write_rows, name=f"aiobt SqliteLogger {path.name}", daemon=True
        )
        self._writer.start()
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
    def consume(self, transitions: Sequence[Transition]) -> None:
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
            self._queue.put(rows)

    # -- the writer thread ----------------------------------------------------------------------
    def _write_rows(self) -> None:
        db = self._db
        stop = False
        while not stop:
            items = [self._queue.get()]
            # Everything queued meanwhile too: one transaction for all of it.
            while not self._queue.empty() and len(items) < _QUEUED_BATCHES:
                items.append(self._queue.get())
            rows = [row for item in items if isinstance(item, list) for row in item]
            if rows and self._writer_error is None:
                try:
                    db.execute("BEGIN")
                    db.executemany(_INSERT, rows)
                    db.execute("COMMIT")
                except sqlite3.Error as exc:
                    self._writer_error = exc
            for item in items:
                if isinstance(item, _Flushed):
                    item.done.set()
                elif item is _STOP:
                    stop = True

    def _raise_writer_error(self) -> None:
        error = self._writer_error
        if error is not None:
            self._writer_error = None
            raise LoggerError(f"SqliteLogger: cannot write '{self.path}': {error}") from error

    def _flush_output(self) -> None:
        marker = _Flushed()
        self._queue.put(marker)
        marker.done.wait()
        self._raise_writer_error()

    def _close_output(self) -> None:
        self._queue.put(_STOP)
        self._writer.join()
        try:
            if self._writer_error is None:
                self._db.execute("PRAGMA optimize;")
        except sqlite3.Error as exc:
            self._writer_error = exc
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
