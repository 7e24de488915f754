"""Synchronous leaves: SyncActionNode, SimpleActionNode, ConditionNode, SimpleConditionNode
(BT.CPP include/behaviortree_cpp/action_node.h, condition_node.h)."""

from __future__ import annotations

__all__ = (
    "ActionNodeBase",
    "ConditionNode",
    "LeafNode",
    "SimpleActionNode",
    "SimpleConditionNode",
    "SyncActionNode",
    "to_status",
)

import inspect
from collections.abc import Callable
from typing import Any, ClassVar

from ..status import NodeStatus, NodeType
from .tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


def to_status(value: object, node: TreeNode) -> NodeStatus:
    """A leaf's return value as a status: a NodeStatus, ``True``/``None`` (SUCCESS) or
    ``False`` (FAILURE)."""
    if isinstance(value, NodeStatus):
        return value
    if value is None or value is True:
        return SUCCESS
    if value is False:
        return FAILURE
    if inspect.isawaitable(value):
        close = getattr(value, "close", None)
        if close is not None:
            close()  # never awaited, on purpose: no "was never awaited" warning on top
        raise TypeError(
            f"node '{node.full_path}' returned an awaitable ({type(value).__name__}) from a "
            "plain function: register an async def (or an object whose __call__ is one) to "
            "have it awaited as a coroutine action"
        )
    raise TypeError(
        f"node '{node.full_path}' returned {value!r}: expected a NodeStatus, True/None "
        "(SUCCESS) or False (FAILURE)"
    )


class LeafNode(TreeNode):
    """A node without children."""


class ActionNodeBase(LeafNode):
    """Base of every action."""

    node_type: ClassVar[NodeType] = NodeType.ACTION


class SyncActionNode(ActionNodeBase):
    """An action that finishes in the tick that starts it: ``tick()`` returns SUCCESS or
    FAILURE; RUNNING is an error."""

    _refuses_running: ClassVar[bool] = True  # TreeNode.execute_tick raises the LogicError


SimpleFunction = Callable[[Any], object]


class SimpleActionNode(SyncActionNode):
    """A ``def fn(node)`` registered with ``register_simple_action``.

    Observers see IDLE -> RUNNING -> result, as in BT.CPP.
    """

    def __init__(self, name: str, config: NodeConfig, function: SimpleFunction) -> None:
        super().__init__(name, config)
        self._function = function

    def tick(self) -> NodeStatus:
        if self.status is IDLE:
            self.set_status(RUNNING)
        return to_status(self._function(self), self)


class ConditionNode(LeafNode):
    """A check: ``tick()`` returns SUCCESS or FAILURE."""

    node_type: ClassVar[NodeType] = NodeType.CONDITION


class SimpleConditionNode(ConditionNode):
    """A ``def fn(node)`` registered with ``register_simple_condition``."""

    def __init__(self, name: str, config: NodeConfig, function: SimpleFunction) -> None:
        super().__init__(name, config)
        self._function = function

    def tick(self) -> NodeStatus:
        return to_status(self._function(self), self)
