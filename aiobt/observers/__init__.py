"""Status-change observers (BT.CPP include/behaviortree_cpp/loggers/)."""

from __future__ import annotations

__all__ = ("ChangeStream", "LoggingObserver", "StatusChange", "StatusChangeLogger", "StdCoutLogger")

from .base import StatusChangeLogger
from .console import StdCoutLogger
from .log_observer import LoggingObserver
from .stream import ChangeStream, StatusChange
