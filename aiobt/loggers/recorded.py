"""A recorded run, from either log a tree leaves on disk: a ``.btlog`` (FileLogger2) or a
SQLite log (SqliteLogger), read into one shape for ``aiobt replay`` and ``aiobt stats``.

Times are microseconds since the first transition of the run (a ``.btlog`` also records when
its logger started; a SQLite log does not): the same run gives the same times in both.
"""

from __future__ import annotations

__all__ = ("RecordedRun", "RecordedTransition", "read_recorded_run")

import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Final

from ..errors import LoggerError
from ..status import NodeStatus
from .btlog import MAGIC, read_btlog
from .node_table import LoggedNode, main_tree_id, nodes_from_tree_xml

_SQLITE_MAGIC: Final = b"SQLite format 3\x00"


@dataclass(frozen=True, slots=True)
class RecordedTransition:
    """One status change: when (µs since the run's first change), which node, from what to
    what."""

    time_us: int
    node: LoggedNode
    previous: NodeStatus
    status: NodeStatus


@dataclass(frozen=True)
class RecordedRun:
    """A run read from a log."""

    path: str
    #: ``"btlog"`` or ``"sqlite"``.
    kind: str
    #: The ID of the logged (main) tree.
    tree_id: str
    #: The logged tree's nodes by uid.
    nodes: dict[int, LoggedNode]
    transitions: list[RecordedTransition]


def _unknown(uid: int) -> LoggedNode:
    return LoggedNode(uid, f"<uid {uid}>", f"<uid {uid}>", "", "")


def _recorded(
    path: str, kind: str, xml: str, changes: list[tuple[int, int, NodeStatus]]
) -> RecordedRun:
    try:
        nodes = nodes_from_tree_xml(xml)
        tree_id = main_tree_id(xml)
    except LoggerError as error:
        raise LoggerError(f"'{path}': {error}") from None
    origin = changes[0][0] if changes else 0
    previous: dict[int, NodeStatus] = {}
    transitions = []
    for time_us, uid, status in changes:
        node = nodes.get(uid) or _unknown(uid)
        transitions.append(
            RecordedTransition(time_us - origin, node, previous.get(uid, NodeStatus.IDLE), status)
        )
        previous[uid] = status
    return RecordedRun(path, kind, tree_id, nodes, transitions)


def _read_sqlite(path: str, session: int | None) -> RecordedRun:
    statuses = {int(status): status for status in NodeStatus}
    try:
        # Read-only: reading a log must never create or change a database.
        db = sqlite3.connect(f"{Path(path).resolve().as_uri()}?mode=ro", uri=True)
    except sqlite3.Error as error:
        raise LoggerError(f"cannot open the SQLite log '{path}': {error}") from None
    try:
        sessions = [row[0] for row in db.execute("SELECT session_id FROM Definitions")]
        if not sessions:
            raise LoggerError(f"'{path}': the SQLite log has no session")
        chosen = sessions[-1] if session is None else session
        if chosen not in sessions:
            known = ", ".join(str(s) for s in sessions)
            raise LoggerError(f"'{path}': no session {chosen} (its sessions: {known})")
        (xml,) = db.execute(
            "SELECT xml_tree FROM Definitions WHERE session_id = ?", (chosen,)
        ).fetchone()
        changes = []
        for timestamp, uid, state in db.execute(
            "SELECT timestamp, node_uid, state FROM Transitions WHERE session_id = ? "
            "ORDER BY timestamp",
            (chosen,),
        ):
            status = statuses.get(state)
            if status is None:
                raise LoggerError(f"'{path}': a transition has the unknown status {state}")
            changes.append((int(timestamp), int(uid), status))
    except sqlite3.Error as error:
        raise LoggerError(f"'{path}' is not a SqliteLogger log: {error}") from None
    finally:
        db.close()
    return _recorded(path, "sqlite", str(xml), changes)


def read_recorded_run(path: str, *, session: int | None = None) -> RecordedRun:
    """Read a ``.btlog`` or a SQLite log (told apart by their first bytes).

    Args:
        path: the log.
        session: the SQLite session to read (default: the last one); ignored for a .btlog.

    Raises:
        LoggerError: the file cannot be read, is neither log, or is corrupt.
    """
    try:
        with open(path, "rb") as file:
            head = file.read(len(_SQLITE_MAGIC))
    except OSError as error:
        raise LoggerError(f"cannot read the log '{path}': {error.strerror or error}") from None
    if head.startswith(_SQLITE_MAGIC):
        return _read_sqlite(path, session)
    if not head.startswith(MAGIC[: len(head)]) or not head:
        raise LoggerError(
            f"'{path}' is neither a .btlog (FileLogger2) nor a SQLite log (SqliteLogger)"
        )
    log = read_btlog(path)
    changes = [(t.time_us, t.uid, t.status) for t in log.transitions]
    return _recorded(path, "btlog", log.xml, changes)
