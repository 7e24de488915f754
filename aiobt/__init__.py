"""aiobt: BehaviorTree.CPP 4 trees on structured concurrency (anyio: asyncio and trio).

Layers, bottom up: ``status`` and ``errors``; ``blackboard``, ``convert`` and ``script``;
``ports`` and ``nodes`` (the synchronous tick); ``tree`` (the async shell: scope, tick loops,
halting); ``xml`` (reader and builder); ``factory``; ``observers``; ``testing``.
"""

from __future__ import annotations

from .blackboard import Blackboard as Blackboard, Entry as Entry
from .errors import (
    BehaviorTreeError as BehaviorTreeError,
    BlackboardError as BlackboardError,
    ExecutionError as ExecutionError,
    HaltTimeoutError as HaltTimeoutError,
    LogicError as LogicError,
    NodeExecutionError as NodeExecutionError,
    PortError as PortError,
    RegistrationError as RegistrationError,
    ScriptError as ScriptError,
    ScriptSyntaxError as ScriptSyntaxError,
    TreeStateError as TreeStateError,
    UnknownNodeError as UnknownNodeError,
    XMLError as XMLError,
)
from .factory import BehaviorTreeFactory as BehaviorTreeFactory
from .nodes.control_node import ControlNode as ControlNode
from .nodes.coroutine import (
    CoroActionNode as CoroActionNode,
    StatefulActionNode as StatefulActionNode,
)
from .nodes.decorator_node import DecoratorNode as DecoratorNode
from .nodes.leaf import (
    ActionNodeBase as ActionNodeBase,
    ConditionNode as ConditionNode,
    SyncActionNode as SyncActionNode,
)
from .nodes.tree_node import NodeConfig as NodeConfig, TreeNode as TreeNode
from .observers import StatusChangeLogger as StatusChangeLogger, StdCoutLogger as StdCoutLogger
from .ports import (
    PortDirection as PortDirection,
    PortInfo as PortInfo,
    bidirectional_port as bidirectional_port,
    input_port as input_port,
    output_port as output_port,
)
from .status import NodeStatus as NodeStatus, NodeType as NodeType
from .tree import Tree as Tree

__version__ = "0.1.0"

__all__ = (
    "ActionNodeBase",
    "BehaviorTreeError",
    "BehaviorTreeFactory",
    "Blackboard",
    "BlackboardError",
    "ConditionNode",
    "ControlNode",
    "CoroActionNode",
    "DecoratorNode",
    "Entry",
    "ExecutionError",
    "HaltTimeoutError",
    "LogicError",
    "NodeConfig",
    "NodeExecutionError",
    "NodeStatus",
    "NodeType",
    "PortDirection",
    "PortError",
    "PortInfo",
    "RegistrationError",
    "ScriptError",
    "ScriptSyntaxError",
    "StatefulActionNode",
    "StatusChangeLogger",
    "StdCoutLogger",
    "SyncActionNode",
    "Tree",
    "TreeNode",
    "TreeStateError",
    "UnknownNodeError",
    "XMLError",
    "bidirectional_port",
    "input_port",
    "output_port",
)
