"""aiobt: BehaviorTree.CPP 4 trees on structured concurrency (anyio: asyncio and trio).

Layers, bottom up: ``status`` and ``errors``; ``blackboard``, ``convert`` and ``script``;
``ports`` and ``nodes`` (the synchronous tick); ``tree`` (the async shell: scope, tick loops,
halting); ``xml`` (reader, builder, writer); ``factory``; ``observers`` and ``loggers``;
``json_export``; ``testing``.
"""

from __future__ import annotations

from .blackboard import Blackboard as Blackboard
from .blackboard import Entry as Entry
from .convert import register_converter as register_converter
from .errors import ActionCancelledError as ActionCancelledError
from .errors import BehaviorTreeError as BehaviorTreeError
from .errors import BlackboardError as BlackboardError
from .errors import ExecutionError as ExecutionError
from .errors import HaltTimeoutError as HaltTimeoutError
from .errors import JSONConversionError as JSONConversionError
from .errors import LoadWarning as LoadWarning
from .errors import LoggerError as LoggerError
from .errors import LogicError as LogicError
from .errors import NodeExecutionError as NodeExecutionError
from .errors import NodeLookupError as NodeLookupError
from .errors import PortError as PortError
from .errors import RegistrationError as RegistrationError
from .errors import ScriptError as ScriptError
from .errors import ScriptSyntaxError as ScriptSyntaxError
from .errors import TreeStateError as TreeStateError
from .errors import UnknownNodeError as UnknownNodeError
from .errors import XMLError as XMLError
from .factory import BehaviorTreeFactory as BehaviorTreeFactory
from .nodes.control_node import ControlNode as ControlNode
from .nodes.coroutine import CoroActionNode as CoroActionNode
from .nodes.coroutine import StatefulActionNode as StatefulActionNode
from .nodes.decorator_node import DecoratorNode as DecoratorNode
from .nodes.leaf import ActionNodeBase as ActionNodeBase
from .nodes.leaf import ConditionNode as ConditionNode
from .nodes.leaf import SyncActionNode as SyncActionNode
from .nodes.tree_node import NodeConfig as NodeConfig
from .nodes.tree_node import TreeNode as TreeNode
from .observers import BatchLogger as BatchLogger
from .observers import NodeStatistics as NodeStatistics
from .observers import StatusChangeLogger as StatusChangeLogger
from .observers import StdCoutLogger as StdCoutLogger
from .observers import TreeObserver as TreeObserver
from .ports import PortDirection as PortDirection
from .ports import PortInfo as PortInfo
from .ports import bidirectional_port as bidirectional_port
from .ports import input_port as input_port
from .ports import output_port as output_port
from .status import NodeStatus as NodeStatus
from .status import NodeType as NodeType
from .tree import Tree as Tree
from .xml.writer import write_tree_nodes_model_xml as write_tree_nodes_model_xml
from .xml.writer import write_tree_to_xml as write_tree_to_xml

__version__ = "0.1.0"

__all__ = (
    "ActionCancelledError",
    "ActionNodeBase",
    "BatchLogger",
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
    "JSONConversionError",
    "LoadWarning",
    "LoggerError",
    "LogicError",
    "NodeConfig",
    "NodeExecutionError",
    "NodeLookupError",
    "NodeStatistics",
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
    "TreeObserver",
    "TreeStateError",
    "UnknownNodeError",
    "XMLError",
    "bidirectional_port",
    "input_port",
    "output_port",
    "register_converter",
    "write_tree_nodes_model_xml",
    "write_tree_to_xml",
)
