"""Loggers of a running tree: what happened, on disk (BT.CPP include/behaviortree_cpp/loggers/).

* ``FileLogger2``: a ``.btlog`` file, byte-compatible with BT.CPP's; Groot2 replays it.
* ``Groot2Publisher``: Groot2's live monitoring, hooks and breakpoints (``aiobt[groot]``).
* ``SqliteLogger``: a SQLite database with BT.CPP's schema; every row is kept on close.
* ``JsonLinesLogger``: one JSON object per line (schema in docs/observability.md).
* ``ChromeTraceLogger``: a Chrome/Perfetto trace (Trace Event Format) of the run.
* ``read_btlog``, ``write_chrome_trace_from_btlog``: read a ``.btlog`` back, convert it.

All of them are ``BatchLogger`` s: they take the tree's status changes in batches, so they
cost the tick little, and write their files through buffers (see ``aiobt.observers.batch``).
"""

from __future__ import annotations

from .btlog import BtLog as BtLog
from .btlog import BtLogTransition as BtLogTransition
from .btlog import read_btlog as read_btlog
from .chrome_trace import ChromeTraceBuilder as ChromeTraceBuilder
from .chrome_trace import ChromeTraceLogger as ChromeTraceLogger
from .chrome_trace import write_chrome_trace_from_btlog as write_chrome_trace_from_btlog
from .file_logger_v2 import FileLogger2 as FileLogger2
from .groot2 import Groot2Publisher as Groot2Publisher
from .jsonl_logger import JsonLinesLogger as JsonLinesLogger
from .node_table import LoggedNode as LoggedNode
from .sqlite_logger import SqliteLogger as SqliteLogger

__all__ = (
    "BtLog",
    "BtLogTransition",
    "ChromeTraceBuilder",
    "ChromeTraceLogger",
    "FileLogger2",
    "Groot2Publisher",
    "JsonLinesLogger",
    "LoggedNode",
    "SqliteLogger",
    "read_btlog",
    "write_chrome_trace_from_btlog",
)
