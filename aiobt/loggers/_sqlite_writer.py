"""The writer thread of a SqliteLogger: rows queued by the tick, inserted by the thread.

Two kinds of work come in. Rows as tuples (``executemany``: the unbatched logger, with an
``extra_callback``), and runs of rows with consecutive timestamps as one JSON array of
integers, inserted by a single ``INSERT ... SELECT ... FROM json_each(?)``: SQLite expands
it in C while the thread holds no GIL, so the tick keeps running meanwhile. Each value
packs a row: ``uid << 3 | state``, plus ``duration << 19`` on the change that ends a
RUNNING period; the run's first timestamp is a parameter, the others follow it by 1 µs.

The queue is bounded in rows: a tree that changes faster than SQLite inserts (about 0.4 µs
a row, whatever the thread) makes the tick wait for the writer rather than queue without
limit.
"""

from __future__ import annotations

__all__ = ("DURATION_SHIFT", "UID_SHIFT", "SqliteWriter")

import contextlib
import sqlite3
import threading
from collections import deque
from typing import Final

Row = tuple[int, int, int, int, int, str]
#: ``(first timestamp, "[v, v, ...]")``: rows with consecutive timestamps.
Run = tuple[int, str]

UID_SHIFT: Final = 3
DURATION_SHIFT: Final = 19
_INSERT: Final = "INSERT INTO Transitions VALUES (?, ?, ?, ?, ?, ?)"
_INSERT_RUN: Final = (
    # Plain ``?`` placeholders, in order: Python 3.12 deprecates numbered ones (``?1``) bound
    # from a sequence, and 3.14 refuses them.
    "INSERT INTO Transitions SELECT ? + key, ?, "
    f"(value >> {UID_SHIFT}) & 65535, value >> {DURATION_SHIFT}, value & 7, '' "
    "FROM json_each(?)"
)
#: Rows queued (not yet inserted) at most before ``put`` waits.
QUEUED_ROWS: Final = 1 << 20
#: Rows inserted at most before the writer commits them (it commits sooner when idle).
COMMIT_ROWS: Final = 1 << 20


class _Marker:
    """Queued by ``flush()``: set once everything before it is committed."""

    def __init__(self) -> None:
        self.done = threading.Event()


class _Work:
    """Rows to insert: tuples, or runs; ``count`` rows in all."""

    __slots__ = ("count", "rows", "runs")

    def __init__(self, rows: list[Row], runs: list[Run], count: int) -> None:
        self.rows = rows
        self.runs = runs
        self.count = count


class SqliteWriter:
    """Inserts the queued rows of one session into ``db`` from its own thread.

    ``error`` is the first ``sqlite3.Error`` it met (it writes nothing more after one).
    """

    def __init__(self, db: sqlite3.Connection, session_id: int, name: str) -> None:
        self._db = db
        self._session = session_id
        #: Work, flush markers, and None to stop.
        self._items: deque[_Work | _Marker | None] = deque()
        self._queued = 0  # rows queued or being inserted
        self._changed = threading.Condition()
        self.error: Exception | None = None
        self._thread = threading.Thread(target=self._serve, name=name, daemon=True)
        self._thread.start()

    # -- the tick side --------------------------------------------------------------------------
    def put_rows(self, rows: list[Row]) -> None:
        self._put(_Work(rows, [], len(rows)))

    def put_runs(self, runs: list[Run], count: int) -> None:
        self._put(_Work([], runs, count))

    def _put(self, work: _Work) -> None:
        with self._changed:
            while self._queued and self._queued + work.count > QUEUED_ROWS:
                self._changed.wait()
            self._items.append(work)
            self._queued += work.count
            self._changed.notify_all()

    def flush(self) -> None:
        """Wait until every row queued so far is committed."""
        marker = _Marker()
        self._append(marker)
        marker.done.wait()

    def close(self) -> None:
        """Write what is queued, then stop the thread."""
        self._append(None)
        self._thread.join()

    def _append(self, item: _Marker | None) -> None:
        with self._changed:
            self._items.append(item)
            self._changed.notify_all()

    # -- the thread -------------------------------------------------------------------------------
    def _serve(self) -> None:
        """Insert what comes, in one transaction while work keeps coming: it is committed
        when the thread has caught up, every ``COMMIT_ROWS`` rows, and before a flush or the
        end is acknowledged (each commit costs the disk's syncs)."""
        uncommitted = 0
        stop = False
        while not stop:
            with self._changed:
                while not self._items:
                    self._changed.wait()
                items = list(self._items)
                self._items.clear()
            work = [item for item in items if isinstance(item, _Work)]
            for piece in work:
                if self.error is None:
                    uncommitted += self._insert(piece)
            with self._changed:
                self._queued -= sum(piece.count for piece in work)
                self._changed.notify_all()
                caught_up = not self._items
            marked = len(work) < len(items)  # a flush marker, or the end
            if self._db.in_transaction and (caught_up or marked or uncommitted >= COMMIT_ROWS):
                self._commit()
                uncommitted = 0
            for item in items:
                if isinstance(item, _Marker):
                    item.done.set()
                elif item is None:
                    stop = True

    def _insert(self, work: _Work) -> int:
        """Insert ``work`` in the open transaction (opened if need be); the rows inserted."""
        db = self._db
        session = self._session
        try:
            if not db.in_transaction:
                db.execute("BEGIN")
            for first, values in work.runs:
                db.execute(_INSERT_RUN, (first, session, values))
            if work.rows:
                db.executemany(_INSERT, work.rows)
        except Exception as exc:  # any failure, not only sqlite3.Error: the thread must live on
            self.error = exc
            self._rollback()
            return 0
        return work.count

    def _commit(self) -> None:
        try:
            self._db.execute("COMMIT")
        except Exception as exc:  # any failure, not only sqlite3.Error: the thread must live on
            self.error = exc
            self._rollback()

    def _rollback(self) -> None:
        if self._db.in_transaction:
            with contextlib.suppress(sqlite3.Error):  # the error kept says what went wrong
                self._db.execute("ROLLBACK")
