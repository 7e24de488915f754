"""Status-change observers (BT.CPP include/behaviortree_cpp/loggers/).

* ``StatusChangeLogger``: a callback on every change, synchronously (BT.CPP's base class).
* ``BatchLogger``: the changes in batches, off the tick's hot path (the loggers of
  ``aiobt.loggers`` and ``TreeObserver`` are batch loggers).
* ``TreeObserver``: per-node statistics.
* ``StdCoutLogger``: one line per change.
"""

from __future__ import annotations

__all__ = (
    "BatchLogger",
    "ChangeStream",
    "LoggingObserver",
    "NodeStatistics",
    "StatusChange",
    "StatusChangeLogger",
    "StdCoutLogger",
    "Transition",
    "TreeObserver",
)

from .base import StatusChangeLogger
from .batch import BatchLogger, Transition
from .console import StdCoutLogger
from .log_observer import LoggingObserver
from .stream import ChangeStream, StatusChange
from .tree_observer import NodeStatistics, TreeObserver
