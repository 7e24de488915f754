"""aiobt: BehaviorTree.CPP 4 trees on structured concurrency (anyio: asyncio and trio)."""

from __future__ import annotations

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
from .status import NodeStatus as NodeStatus, NodeType as NodeType

__version__ = "0.1.0"
