"""``LoggingObserver``: status changes as records of Python's ``logging``."""

from __future__ import annotations

__all__ = ("LoggingObserver",)

import logging
from typing import TYPE_CHECKING

from ..status import NodeStatus
from .base import StatusChangeLogger

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree


class LoggingObserver(StatusChangeLogger):
    """Log every status change of ``tree`` to ``logger`` (default ``logging.getLogger(
    "aiobt.tree")``): ``"<path> RUNNING -> SUCCESS"`` at ``level`` (FAILURE at ``failure_level``),
    with ``bt_path``, ``bt_id``, ``bt_previous``, ``bt_status`` and ``bt_timestamp`` as record
    attributes for structured handlers."""

    def __init__(
        self,
        tree: Tree,
        logger: logging.Logger | None = None,
        level: int = logging.DEBUG,
        failure_level: int = logging.INFO,
    ) -> None:
        super().__init__(tree)
        self.logger = logger if logger is not None else logging.getLogger("aiobt.tree")
        self.level = level
        self.failure_level = failure_level

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        level = self.failure_level if status is NodeStatus.FAILURE else self.level
        if self.logger.isEnabledFor(level):
            self.logger.log(
                level,
                "%s %s -> %s",
                node.full_path,
                prev_status.name,
                status.name,
                extra={
                    "bt_path": node.full_path,
                    "bt_id": node.registration_id,
                    "bt_previous": prev_status.name,
                    "bt_status": status.name,
                    "bt_timestamp": timestamp,
                },
            )
