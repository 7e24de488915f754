"""Status-change observers (BT.CPP include/behaviortree_cpp/loggers/)."""

from __future__ import annotations

__all__ = ("StatusChangeLogger", "StdCoutLogger")

from .base import StatusChangeLogger
from .console import StdCoutLogger
