"""Hand-made logs of a known run for the replay and stats tests: the same run as a
``.btlog`` and as a SQLite log (BT.CPP's formats), with exact times.

The run: a Sequence over ``w`` (a Wait, RUNNING 1.5 s then SUCCESS) and ``c`` (a Condition
that fails); then the Sequence again, halted while ``w`` has been RUNNING 0.25 s.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Final

from aiobt.loggers.btlog import MAGIC, RECORD, VERSION
from aiobt.status import NodeStatus

TREE_XML: Final = """<root BTCPP_format="4">
  <BehaviorTree ID="Patrol" _fullpath="">
    <Sequence _uid="1">
      <Wait name="w" seconds="1.5" _uid="2"/>
      <IsDocked name="c" _uid="3"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Wait"/>
    <Condition ID="IsDocked"/>
  </TreeNodesModel>
</root>"""

IDLE, R, S, F = NodeStatus.IDLE, NodeStatus.RUNNING, NodeStatus.SUCCESS, NodeStatus.FAILURE
#: (µs since the start, uid, new status).
CHANGES: Final = [
    (100, 1, R),
    (110, 2, R),
    (1_500_110, 2, S),
    (1_500_120, 3, F),
    (1_500_130, 2, IDLE),
    (1_500_140, 3, IDLE),
    (1_500_150, 1, F),
    (1_500_160, 1, IDLE),
    (2_000_100, 1, R),
    (2_000_110, 2, R),
    (2_250_110, 2, IDLE),
    (2_250_120, 1, IDLE),
]
START_US: Final = 1_700_000_000_000_000


def write_btlog(path: Path) -> Path:
    xml = TREE_XML.encode()
    data = MAGIC + bytes([VERSION]) + len(xml).to_bytes(4, "little") + xml
    data += START_US.to_bytes(8, "little")
    data += b"".join(RECORD.pack(t | uid << 48, status) for t, uid, status in CHANGES)
    path.write_bytes(data)
    return path


def write_sqlite(path: Path, sessions: int = 1) -> Path:
    """BT.CPP's SqliteLogger schema; every session holds the run (the last is read)."""
    db = sqlite3.connect(path)
    db.executescript(
        "CREATE TABLE Transitions (timestamp INTEGER PRIMARY KEY NOT NULL, session_id INTEGER "
        "NOT NULL, node_uid INTEGER NOT NULL, duration INTEGER, state INTEGER NOT NULL, "
        "extra_data VARCHAR);"
        "CREATE TABLE Nodes (session_id INTEGER NOT NULL, fullpath VARCHAR, node_uid INTEGER "
        "NOT NULL);"
        "CREATE TABLE Definitions (session_id INTEGER PRIMARY KEY AUTOINCREMENT, date TEXT NOT "
        "NULL, xml_tree TEXT NOT NULL);"
    )
    for session in range(1, sessions + 1):
        db.execute("INSERT INTO Definitions (date, xml_tree) VALUES ('now', ?)", (TREE_XML,))
        offset = START_US + session * 10_000_000
        db.executemany(
            "INSERT INTO Transitions VALUES (?, ?, ?, 0, ?, '')",
            [(offset + t, session, uid, int(status)) for t, uid, status in CHANGES],
        )
    db.commit()
    db.close()
    return path
