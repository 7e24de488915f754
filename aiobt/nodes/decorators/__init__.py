"""Built-in decorator nodes; `NODES` maps each XML ID to its class (SubTree is added apart)."""

from __future__ import annotations

__all__ = (
    "NODES",
    "DelayNode",
    "EntryUpdatedDecorator",
    "ForceFailureNode",
    "ForceSuccessNode",
    "InverterNode",
    "KeepRunningUntilFailureNode",
    "LoopBoolNode",
    "LoopDoubleNode",
    "LoopIntNode",
    "LoopNode",
    "LoopStringNode",
    "PreconditionNode",
    "RepeatNode",
    "RetryNode",
    "RunOnceNode",
    "SkipUnlessUpdatedNode",
    "TimeoutNode",
    "WaitValueUpdateNode",
)

from ..tree_node import TreeNode
from .delay_node import DelayNode as DelayNode
from .force_failure_node import ForceFailureNode as ForceFailureNode
from .force_success_node import ForceSuccessNode as ForceSuccessNode
from .inverter_node import InverterNode as InverterNode
from .keep_running_until_failure_node import (
    KeepRunningUntilFailureNode as KeepRunningUntilFailureNode,
)
from .loop_node import LoopBoolNode as LoopBoolNode
from .loop_node import LoopDoubleNode as LoopDoubleNode
from .loop_node import LoopIntNode as LoopIntNode
from .loop_node import LoopNode as LoopNode
from .loop_node import LoopStringNode as LoopStringNode
from .repeat_node import RepeatNode as RepeatNode
from .retry_node import RetryNode as RetryNode
from .run_once_node import RunOnceNode as RunOnceNode
from .script_precondition import PreconditionNode as PreconditionNode
from .timeout_node import TimeoutNode as TimeoutNode
from .updated_decorator import EntryUpdatedDecorator as EntryUpdatedDecorator
from .updated_decorator import SkipUnlessUpdatedNode as SkipUnlessUpdatedNode
from .updated_decorator import WaitValueUpdateNode as WaitValueUpdateNode

#: In the order of BT.CPP's factory registrations (src/bt_factory.cpp).
NODES: dict[str, type[TreeNode]] = {
    "Inverter": InverterNode,
    "ForceSuccess": ForceSuccessNode,
    "ForceFailure": ForceFailureNode,
    "Repeat": RepeatNode,
    "RetryUntilSuccessful": RetryNode,
    "KeepRunningUntilFailure": KeepRunningUntilFailureNode,
    "Timeout": TimeoutNode,
    "Delay": DelayNode,
    "RunOnce": RunOnceNode,
    "Precondition": PreconditionNode,
    "LoopInt": LoopIntNode,
    "LoopBool": LoopBoolNode,
    "LoopDouble": LoopDoubleNode,
    "LoopString": LoopStringNode,
    "SkipUnlessUpdated": SkipUnlessUpdatedNode,
    "WaitValueUpdate": WaitValueUpdateNode,
}
