"""The writer thread of a SqliteLogger: rows queued by the tick, inserted by the thread.

Two kinds of work come in. Rows as tuples (``executemany``: the unbatched logger, with an
``extra_callback``), and runs of rows with consecutive timestamps as one JSON array of
integers, inserted by a single ``INSERT ... SELECT ... FROM json_each(?)``: SQLite expands
it in C while the thread holds no GIL, so the tick keeps running meanwhile. Each value
packs a row: ``uid << 3 | state``, plus ``duration << 19`` on the change that ends a
RUNNING period; the run's first timestamp is a parameter, the others follow it by 1 µs.

The queue is bounded in rows: a tree that changes faster than SQLite inserts (about 0.3 µs
a row, whatever the thread) makes the tick wait for the writer rather than queue without
limit.
"""

from __future__ import annotations

__all__ = ("DURATION_SHIFT", "UID_SHIFT", "SqliteWriter")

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
    "INSERT INTO Transitions SELECT ?1 + key, ?2, "
    f"(value >> {UID_SHIFT}) & 65535, value >> {DURATION_SHIFT}, value & 7, '' "
    "FROM json_each(?3)"
)
#: Rows queued (not yet committed) at most before ``put`` waits.
QUEUED_ROWS: Final = 1 << 20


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
        self._queued = 0  # rows queued or being written
        self._changed = threading.Condition()
        self.error: sqlite3.Error | None = None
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
        stop = False
        while not stop:
            with self._changed:
                while not self._items:
                    self._changed.wait()
                items = list(self._items)
                self._items.clear()
            work = [item for item in items if isinstance(item, _Work)]
            if work and self.error is None:
                try:
                    self._write(work)
                except sqlite3.Error as exc:
                    self.error = exc
            with self._changed:
                self._queued -= sum(item.count for item in work)
                self._changed.notify_all()
            for item in items:
                if isinstance(item, _Marker):
                    item.done.set()
                elif item is None:
                    stop = True

    def _write(self, work: list[_Work]) -> None:
        """Everything queued meanwhile in one transaction."""
        db = self._db
        session = self._session
        db.execute("BEGIN")
        for item in work:
            for first, values in item.runs:
                db.execute(_INSERT_RUN, (first, session, values))
            if item.rows:
                db.executemany(_INSERT, item.rows)
        db.execute("COMMIT")
