"""The ``.btlog`` format of BT.CPP's FileLogger2 (src/loggers/bt_file_logger_v2.cpp), and a
reader for it.

Layout (integers little-endian)::

    offset  size  content
    0       18    b"BTCPP4-FileLogger2"
    18      1     format version, 1
    19      4     int32 N: length of the tree XML
    23      N     the tree XML: write_tree_to_xml(tree, True, True), UTF-8, no NUL
    23+N    8     int64: the logger's start time, microseconds since the Unix epoch
    31+N    9*k   k transitions: uint48 microseconds since the start time, uint16 node uid,
                  uint8 new status (0 IDLE, 1 RUNNING, 2 SUCCESS, 3 FAILURE, 4 SKIPPED)

Groot2 opens such a file in its Log Replay view. From the command line::

    python -m aiobt.loggers run.btlog                    # one line per transition
    python -m aiobt.loggers run.btlog --chrome run.json  # a Chrome/Perfetto trace
"""

from __future__ import annotations

__all__ = (
    "MAGIC",
    "RECORD",
    "VERSION",
    "BtLog",
    "BtLogTransition",
    "main",
    "read_btlog",
)

import argparse
import struct
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

from ..errors import LoggerError
from ..status import NodeStatus
from .node_table import LoggedNode, main_tree_id, nodes_from_tree_xml

MAGIC: Final = b"BTCPP4-FileLogger2"
VERSION: Final = 1
#: One transition: ``(microseconds | uid << 48, status)`` packs the 6+2+1 bytes in one go.
RECORD: Final = struct.Struct("<QB")
_HEADER: Final = struct.Struct("<i")
_START: Final = struct.Struct("<q")
_MICROSECONDS: Final = (1 << 48) - 1


@dataclass(frozen=True, slots=True)
class BtLogTransition:
    """One record: when (µs since the log's start), which node, which new status."""

    time_us: int
    uid: int
    status: NodeStatus


@dataclass
class BtLog:
    """A ``.btlog`` file, read."""

    #: The tree as written by ``write_tree_to_xml(tree, True, True)``.
    xml: str
    #: The logger's start, microseconds since the Unix epoch.
    start_us: int
    transitions: list[BtLogTransition] = field(default_factory=list)
    #: Bytes after the last whole record (a file cut while it was written).
    trailing_bytes: int = 0

    def nodes(self) -> dict[int, LoggedNode]:
        """The logged tree's nodes by uid (from the embedded XML)."""
        return nodes_from_tree_xml(self.xml)

    def tree_id(self) -> str:
        """The ID of the logged (main) tree."""
        return main_tree_id(self.xml)


def read_btlog(path: str | Path) -> BtLog:
    """Read a ``.btlog`` written by aiobt's or BT.CPP's FileLogger2.

    Raises:
        LoggerError: the file cannot be read, is not a FileLogger2 log, or its header is cut.
    """
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise LoggerError(f"cannot read the log '{path}': {exc.strerror or exc}") from None
    if not data.startswith(MAGIC):
        raise LoggerError(f"'{path}' is not a FileLogger2 log (it does not start with {MAGIC!r})")
    offset = len(MAGIC)
    if len(data) < offset + 1 + _HEADER.size:
        raise LoggerError(f"'{path}': the header is cut")
    version = data[offset]
    if version != VERSION:
        raise LoggerError(
            f"'{path}': unknown FileLogger2 version {version} (aiobt reads {VERSION})"
        )
    (length,) = _HEADER.unpack_from(data, offset + 1)
    xml_start = offset + 1 + _HEADER.size
    records_start = xml_start + length + _START.size
    if length < 0 or len(data) < records_start:
        raise LoggerError(f"'{path}': the tree XML or the start time is cut")
    try:
        xml = data[xml_start : xml_start + length].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise LoggerError(f"'{path}': the tree XML is not UTF-8 ({exc})") from None
    (start_us,) = _START.unpack_from(data, xml_start + length)
    size = RECORD.size
    whole = (len(data) - records_start) // size
    statuses = {int(status): status for status in NodeStatus}
    transitions: list[BtLogTransition] = []
    for packed, code in RECORD.iter_unpack(data[records_start : records_start + whole * size]):
        status = statuses.get(code)
        if status is None:
            raise LoggerError(f"'{path}': a transition has the unknown status {code}")
        transitions.append(BtLogTransition(packed & _MICROSECONDS, packed >> 48, status))
    trailing = len(data) - records_start - whole * size
    return BtLog(xml, start_us, transitions, trailing)


def _describe(log: BtLog) -> str:
    nodes = log.nodes()
    lines = [f"start {log.start_us} µs since the epoch, {len(log.transitions)} transitions"]
    previous: dict[int, NodeStatus] = {}
    for record in log.transitions:
        node = nodes.get(record.uid)
        label = node.path if node is not None else f"<uid {record.uid}>"
        before = previous.get(record.uid, NodeStatus.IDLE)
        previous[record.uid] = record.status
        lines.append(
            f"{record.time_us / 1e6:12.6f}  {record.uid:5d}  {label}  "
            f"{before.name} -> {record.status.name}"
        )
    if log.trailing_bytes:
        lines.append(f"({log.trailing_bytes} trailing bytes: the last record is cut)")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m aiobt.loggers LOG [--chrome OUT]``: print or convert a log."""
    parser = argparse.ArgumentParser(
        prog="python -m aiobt.loggers", description="Print or convert a .btlog file."
    )
    parser.add_argument("log", help="the .btlog file")
    parser.add_argument("--chrome", metavar="OUT", help="write a Chrome/Perfetto trace instead")
    args = parser.parse_args(argv)
    try:
        log = read_btlog(args.log)
        if args.chrome:
            from .chrome_trace import write_chrome_trace_from_btlog

            write_chrome_trace_from_btlog(log, args.chrome)
        else:
            sys.stdout.write(_describe(log))
    except LoggerError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 1
    return 0
