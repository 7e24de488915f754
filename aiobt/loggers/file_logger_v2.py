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
from ..observers.batch import FLUSH_INTERVAL, BatchLogger, Transition
from ..xml.writer import write_tree_to_xml
from ._files import open_binary, writing
from .btlog import _HEADER, _START, MAGIC, RECORD, VERSION
from .node_table import check_uint16_uids

if TYPE_CHECKING:
    from ..tree import Tree

_MICROSECONDS: Final = (1 << 48) - 1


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

    def consume(self, transitions: Sequence[Transition]) -> None:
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
        if transitions and transitions[-1][0] - self._last_flush >= FLUSH_INTERVAL:
            self._last_flush = transitions[-1][0]
            self._flush_output()

    def _flush_output(self) -> None:
        with writing("FileLogger2", self.path):
            self._file.flush()

    def _close_output(self) -> None:
        with writing("FileLogger2", self.path):
            self._file.close()

    def __repr__(self) -> str:
        return f"<FileLogger2 {str(self.path)!r}{' closed' if self.closed else ''}>"
