"""Scripted leaves with counters, a transition recorder, and the two engines' drivers used
by the decorator tests.

A scripted leaf type is registered with the statuses it returns: every call (``on_start``,
``on_running``, or a condition's ``tick``) takes the next one, and the last one repeats. The
cursor belongs to the node instance and is never rewound (not by a halt, not by a restart),
as in the shared conformance cases.
"""

from __future__ import annotations

__all__ = (
    "FAILURE",
    "IDLE",
    "RUNNING",
    "SKIPPED",
    "SUCCESS",
    "Leaves",
    "Recorder",
    "ScriptedAction",
    "RunStep",
    "ScriptedCondition",
    "Step",
    "run_aiobt",
    "run_oracle",
    "statuses",
    "wrap",
)

from collections.abc import Mapping, Sequence
from typing import Any, Literal

import aiobt
from aiobt import NodeStatus
from aiobt.nodes.coroutine import StatefulActionNode
from aiobt.nodes.leaf import ConditionNode
from aiobt.nodes.tree_node import NodeConfig, TreeNode
from aiobt.observers.base import StatusChangeLogger

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

Kind = Literal["action", "condition"]
#: Leaf type ID -> (kind, the statuses it returns in turn).
LeafSpecs = Mapping[str, tuple[Kind, Sequence[NodeStatus]]]
#: A step: "e" tick_exactly_once, "o" tick_once, "w" tick_while_running, "h" halt_tree.
Step = Literal["e", "o", "w", "h"]
#: A step of run_aiobt / run_oracle: a Step, or ("set", key, value) on the root blackboard.
RunStep = Step | tuple[str, str, object]
#: Per leaf instance name: its counters ("starts", "runs", "halts" or "ticks").
Counters = dict[str, dict[str, int]]


def wrap(body: str, *subtrees: str) -> str:
    """A whole document whose main tree ``Main`` is ``body``; ``subtrees`` are appended."""
    return (
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        f'<BehaviorTree ID="Main">{body}</BehaviorTree>{"".join(subtrees)}</root>'
    )


class _Script:
    """The statuses one leaf instance returns, in turn; the last one repeats."""

    def __init__(self, returns: Sequence[NodeStatus]) -> None:
        if not returns:
            raise ValueError("a scripted leaf needs at least one status")
        self.returns = tuple(returns)
        self.cursor = 0

    def next(self) -> NodeStatus:
        status = self.returns[min(self.cursor, len(self.returns) - 1)]
        self.cursor += 1
        return status


class ScriptedAction(StatefulActionNode):
    """A stateful action: ``on_start`` and ``on_running`` return the next scripted status."""

    def __init__(self, name: str, config: NodeConfig, returns: Sequence[NodeStatus]) -> None:
        super().__init__(name, config)
        self._script = _Script(returns)
        self.starts = 0
        self.runs = 0
        self.halts = 0

    def on_start(self) -> NodeStatus:
        self.starts += 1
        return self._script.next()

    def on_running(self) -> NodeStatus:
        self.runs += 1
        return self._script.next()

    def on_halted(self) -> None:
        self.halts += 1

    def counters(self) -> dict[str, int]:
        return {"starts": self.starts, "runs": self.runs, "halts": self.halts}


class ScriptedCondition(ConditionNode):
    """A condition: each tick returns the next scripted status."""

    def __init__(self, name: str, config: NodeConfig, returns: Sequence[NodeStatus]) -> None:
        super().__init__(name, config)
        self._script = _Script(returns)
        self.ticks = 0

    def tick(self) -> NodeStatus:
        self.ticks += 1
        return self._script.next()

    def counters(self) -> dict[str, int]:
        return {"ticks": self.ticks}


class Leaves:
    """Registers scripted leaf types on a factory and finds their instances by name."""

    def __init__(self, factory: aiobt.BehaviorTreeFactory) -> None:
        self.factory = factory
        self.nodes: dict[str, ScriptedAction | ScriptedCondition] = {}

    def action(self, type_id: str, *returns: NodeStatus) -> None:
        def build(name: str, config: NodeConfig) -> TreeNode:
            node = ScriptedAction(name, config, returns)
            self.nodes[name] = node
            return node

        self.factory.register_builder(type_id, build, ScriptedAction)

    def condition(self, type_id: str, *returns: NodeStatus) -> None:
        def build(name: str, config: NodeConfig) -> TreeNode:
            node = ScriptedCondition(name, config, returns)
            self.nodes[name] = node
            return node

        self.factory.register_builder(type_id, build, ScriptedCondition)

    def register(self, specs: LeafSpecs) -> None:
        for type_id, (kind, returns) in specs.items():
            if kind == "action":
                self.action(type_id, *returns)
            else:
                self.condition(type_id, *returns)

    def __getitem__(self, name: str) -> ScriptedAction | ScriptedCondition:
        return self.nodes[name]

    def counters(self) -> Counters:
        """The counters of every instance that was called at least once."""
        result: Counters = {}
        for name, node in sorted(self.nodes.items()):
            values = node.counters()
            if any(values.values()):
                result[name] = values
        return result


class Recorder(StatusChangeLogger):
    """Records every transition as ``"NAME FROM->TO"``; ``take()`` returns and clears them."""

    def __init__(self, tree: Any) -> None:
        super().__init__(tree)
        self.lines: list[str] = []

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        self.lines.append(f"{node.name} {prev_status.name}->{status.name}")

    def take(self) -> list[str]:
        lines, self.lines = self.lines, []
        return lines


async def statuses(tree: Any, count: int, step: Step = "e") -> list[NodeStatus]:
    """``count`` ticks of one kind, inside the tree's scope (opened by the caller)."""
    result: list[NodeStatus] = []
    for _ in range(count):
        if step == "e":
            result.append(await tree.tick_exactly_once())
        elif step == "o":
            result.append(await tree.tick_once())
        else:
            result.append(await tree.tick_while_running())
    return result


async def run_aiobt(
    xml: str, specs: LeafSpecs, steps: Sequence[RunStep]
) -> tuple[list[str], Counters]:
    """Run ``steps`` on aiobt: the status names of the tick steps ("error: ..." ends the
    run), and the counters of every scripted leaf that was called, taken after the last
    step (before the tree's scope closes)."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.register(specs)
    tree = factory.create_tree_from_text(xml)
    results: list[str] = []
    async with tree:
        try:
            for step in steps:
                if isinstance(step, tuple):
                    tree.root_blackboard().set(step[1], step[2])
                elif step == "h":
                    await tree.halt_tree()
                elif step == "e":
                    results.append((await tree.tick_exactly_once()).name)
                elif step == "o":
                    results.append((await tree.tick_once()).name)
                else:
                    results.append((await tree.tick_while_running()).name)
        except aiobt.NodeExecutionError as exc:
            results.append(f"error: {exc.original_message}")
        # Before the scope closes: leaving it halts what still runs.
        counters = leaves.counters()
    return results, counters


def run_oracle(xml: str, specs: LeafSpecs, steps: Sequence[RunStep]) -> tuple[list[str], Counters]:
    """Run ``steps`` on BehaviorTree.CPP 4.8.2 (behaviortreepy) with the same scripted
    leaves; same result shape as :func:`run_aiobt`."""
    import behaviortreepy as bt

    factory = bt.BehaviorTreeFactory()
    scripts: dict[str, _Script] = {}
    counters: Counters = {}

    def script(type_id: str, node: Any) -> _Script:
        name = node.name()
        if name not in scripts:
            scripts[name] = _Script(specs[type_id][1])
        return scripts[name]

    def count(node: Any, what: str) -> None:
        empty = {"ticks": 0} if what == "ticks" else {"starts": 0, "runs": 0, "halts": 0}
        counters.setdefault(node.name(), empty)[what] += 1

    def status(value: NodeStatus) -> Any:
        return getattr(bt.NodeStatus, value.name)

    for type_id, (kind, _) in specs.items():
        if kind == "action":

            def on_start(node: Any, t: str = type_id) -> Any:
                count(node, "starts")
                return status(script(t, node).next())

            def on_running(node: Any, t: str = type_id) -> Any:
                count(node, "runs")
                return status(script(t, node).next())

            def on_halted(node: Any) -> None:
                count(node, "halts")

            factory.register_simple_stateful_action(type_id, on_start, on_running, on_halted)
        else:

            def tick(node: Any, t: str = type_id) -> Any:
                count(node, "ticks")
                return status(script(t, node).next())

            factory.register_simple_condition(type_id, tick)
    tree = factory.create_tree_from_text(xml)
    results: list[str] = []
    try:
        for step in steps:
            if isinstance(step, tuple):
                _oracle_set(tree.root_blackboard(), step[1], step[2])
            elif step == "h":
                tree.halt_tree()
            elif step == "e":
                results.append(tree.tick_exactly_once().name)
            elif step == "o":
                results.append(tree.tick_once().name)
            else:
                results.append(tree.tick_while_running().name)
    except RuntimeError as exc:
        results.append(f"error: {exc}")
    # A copy, taken now: destroying the tree halts what still runs (more halts counted).
    return results, {name: dict(values) for name, values in sorted(counters.items())}


def _oracle_set(bb: Any, key: str, value: object) -> None:
    if isinstance(value, bool):
        bb.set_bool(key, value)
    elif isinstance(value, int):
        bb.set_int(key, value)
    elif isinstance(value, float):
        bb.set_double(key, value)
    else:
        bb.set_string(key, str(value))
