"""FileLogger2: every transition of a tree in a ``.btlog`` file, byte-compatible with BT.CPP's
(src/loggers/bt_file_logger_v2.cpp); Groot2 replays it. The format is in ``btlog``.

::

    with FileLogger2(tree, "run.btlog"):
        await tree.tick_while_running()

Transitions reach the file through a buffer: at least every 0.1 s while the tree changes,
and on ``flush()`` / ``close()``. Differs from BT.CPP: a skipped node is logged
(``SKIPPED`` then ``IDLE`` records), and there is no writer thread.
"""

from __future__ import annotations

__all__ = ("FileLogger2",)

import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final

from ..errors import LoggerError
from ..observers._segments import Batch, Pattern
from ..observers.batch import FLUSH_INTERVAL, BatchLogger, Transition
from ..status import NodeStatus
from ..xml.writer import write_tree_to_xml
from ._files import open_binary, writing
from .btlog import _HEADER, _START, MAGIC, RECORD, VERSION
from .node_table import check_uint16_uids

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

_MICROSECONDS: Final = (1 << 48) - 1


def _tail(node: TreeNode, prev: NodeStatus, status: NodeStatus) -> bytes:
    """The last 3 bytes of a record: the uint16 uid and the status (the first 6 are the
    time, the same for a whole segment)."""
    return node.uid.to_bytes(2, "little") + bytes((status,))


class FileLogger2(BatchLogger):
    """Log every status change of ``tree`` to ``filepath`` (extension ``.btlog``).

    Args:
        tree: the tree to log.
        filepath: the file to create (overwritten if it exists).

    Raises:
        LoggerError: the extension is not ``.btlog``, the file cannot be created, or the tree
            has more nodes than the format's uint16 uids can number.
    """

    def __init__(self, tree: Tree, filepath: str | Path) -> None:
        path = Path(filepath)
        if path.suffix != ".btlog":
            raise LoggerError(
                f"FileLogger2: the file extension must be [.btlog] (got '{filepath}')"
            )
        check_uint16_uids(tree, "FileLogger2")
        xml = write_tree_to_xml(tree, True, True).encode("utf-8")
        self._file = open_binary(filepath, "FileLogger2")
        self.path = path
        #: The logger's start: microseconds since the Unix epoch (the file's time origin).
        self.start_us = time.time_ns() // 1000
        self._last_flush = time.time()
        self._write(
            MAGIC + bytes([VERSION]) + _HEADER.pack(len(xml)) + xml + _START.pack(self.start_us)
        )
        super().__init__(tree)

    def _write(self, data: bytes) -> None:
        with writing("FileLogger2", self.path):
            self._file.write(data)

    def _consume_batch(self, batch: Batch) -> None:
        # Each segment's changes share their time: its 6 bytes joined between the records'
        # tails (derived once per pattern) make the segment's records, at C speed.
        table = self._recorder.table(_tail, _tail)

        def tails(pattern: Pattern) -> list[bytes]:
            return list(map(table.__getitem__, pattern.codes))

        origin = self.start_us / 1e6
        mask = _MICROSECONDS
        parts: list[bytes] = []
        for pattern, timestamp in batch.segments:
            # int() truncates, as BT.CPP's duration_cast does.
            prefix = (int((timestamp - origin) * 1e6) & mask).to_bytes(6, "little")
            parts.append(prefix)
            parts.append(prefix.join(pattern.derive(_tail, tails)))
        self._write(b"".join(parts))
        self._flush_every_interval(batch.last_time)

    def _flush_every_interval(self, last_time: float) -> None:
        if last_time - self._last_flush >= FLUSH_INTERVAL:
            self._last_flush = last_time
            self._flush_output()

    def consume(self, transitions: Sequence[Transition]) -> None:
        """Each transition as it comes (``_consume_batch`` does the same faster)."""
        pack = RECORD.pack
        # Microseconds since the start, in 48 bits; int() truncates, as BT.CPP's
        # duration_cast does. start is 1e6 times too large: subtract it in seconds.
        origin = self.start_us / 1e6
        mask = _MICROSECONDS
        self._write(
            b"".join(
                [
                    pack((int((t - origin) * 1e6) & mask) | node.uid << 48, status)
                    for t, node, _prev, status in transitions
                ]
            )
        )
        if transitions:
            self._flush_every_interval(transitions[-1][0])

    def _flush_output(self) -> None:
        with writing("FileLogger2", self.path):
            self._file.flush()

    def _close_output(self) -> None:
        with writing("FileLogger2", self.path):
            self._file.close()

    def __repr__(self) -> str:
        return f"<FileLogger2 {str(self.path)!r}{' closed' if self.closed else ''}>"
