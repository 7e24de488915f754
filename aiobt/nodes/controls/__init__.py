"""Built-in control nodes; ``NODES`` maps each XML ID to its class (BT.CPP src/controls/)."""

from __future__ import annotations

__all__ = (
    "NODES",
    "AsyncFallbackNode",
    "AsyncSequenceNode",
    "FallbackNode",
    "IfThenElseNode",
    "ParallelAllNode",
    "ParallelNode",
    "ReactiveFallback",
    "ReactiveSequence",
    "SequenceNode",
    "SequenceWithMemory",
    "Switch2Node",
    "Switch3Node",
    "Switch4Node",
    "Switch5Node",
    "Switch6Node",
    "SwitchNode",
    "TryCatchNode",
    "WhileDoElseNode",
)

from ..tree_node import TreeNode
from .fallback_node import AsyncFallbackNode, FallbackNode
from .if_then_else_node import IfThenElseNode
from .parallel_all_node import ParallelAllNode
from .parallel_node import ParallelNode
from .reactive_fallback import ReactiveFallback
from .reactive_sequence import ReactiveSequence
from .sequence_node import AsyncSequenceNode, SequenceNode
from .sequence_with_memory_node import SequenceWithMemory
from .switch_node import (
    Switch2Node,
    Switch3Node,
    Switch4Node,
    Switch5Node,
    Switch6Node,
    SwitchNode,
)
from .try_catch_node import TryCatchNode
from .while_do_else_node import WhileDoElseNode

#: In the order of BT.CPP's factory registrations (4.10).
NODES: dict[str, type[TreeNode]] = {
    "Sequence": SequenceNode,
    "AsyncSequence": AsyncSequenceNode,
    "SequenceWithMemory": SequenceWithMemory,
    "ReactiveSequence": ReactiveSequence,
    "Fallback": FallbackNode,
    "AsyncFallback": AsyncFallbackNode,
    "ReactiveFallback": ReactiveFallback,
    "Parallel": ParallelNode,
    "ParallelAll": ParallelAllNode,
    "IfThenElse": IfThenElseNode,
    "WhileDoElse": WhileDoElseNode,
    "TryCatch": TryCatchNode,
    "Switch2": Switch2Node,
    "Switch3": Switch3Node,
    "Switch4": Switch4Node,
    "Switch5": Switch5Node,
    "Switch6": Switch6Node,
}
