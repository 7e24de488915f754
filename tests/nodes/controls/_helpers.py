"""Scripted leaves and tick tables for the control-node tests, on aiobt and on the oracle.

A test describes a tree by the body of its ``<BehaviorTree>`` and its leaves by name:

* ``<Act name="a"/>``: a StatefulActionNode; ``on_start`` logs ``a:start``, ``on_running``
  logs ``a:run``, each returning the next status of ``a``'s script; ``on_halted`` logs
  ``a:halt``.
* ``<Cond name="c"/>``: a ConditionNode, ``<Sync name="s"/>``: a SyncActionNode; each tick
  logs ``c:tick`` and returns the next status.

A script is a string of status letters, ``"R R S"``: I(DLE), R(UNNING), S(UCCESS), F(AILURE),
K (SKIPPED). Every call takes the next letter and the last one repeats; a leaf without a
script returns SUCCESS. Halts and restarts do not rewind a script.

Steps, the same for both engines: ``"tick"`` (tick_exactly_once), ``"once"`` (tick_once),
``"halt"`` (halt_tree), ``"set KEY=VALUE"`` (a root blackboard entry: ``true``/``false``,
an integer, ``'quoted'`` or any other text for a string), ``"script NAME=LETTERS"`` (a new
script for a leaf, from its start).

A table row is ``(step, result, log, states)``: ``result`` is the status name a tick returns
(``""`` for the other steps, ``"!text"`` for an error whose message contains ``text``),
``log`` the leaf calls of that step in order (space separated), ``states`` the status letter
of every node whose name starts with a lower-case letter after the step (``"a:R b:I"``;
``"*"``: not checked).
"""

from __future__ import annotations

__all__ = (
    "LETTERS",
    "Case",
    "Row",
    "Script",
    "assert_matches_oracle",
    "check_rows",
    "leaf_classes",
    "make_factory",
    "oracle_callbacks",
    "oracle_params",
    "params",
    "run_aiobt",
    "run_oracle",
    "wrap",
)

import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import pytest

import aiobt
from aiobt import NodeStatus

#: Status letters of the tables.
LETTERS: dict[str, NodeStatus] = {
    "I": NodeStatus.IDLE,
    "R": NodeStatus.RUNNING,
    "S": NodeStatus.SUCCESS,
    "F": NodeStatus.FAILURE,
    "K": NodeStatus.SKIPPED,
}
_LETTER_OF = {status: letter for letter, status in LETTERS.items()}

Row = tuple[str, str, str, str]
#: ``(body, returns, rows)``, one test of a table.
Case = tuple[str, dict[str, str], list[Row]]


def params(cases: Mapping[str, Case]) -> list[Any]:
    """``pytest.param(body, returns, rows, id=name)`` for each case."""
    return [pytest.param(*case, id=name) for name, case in cases.items()]


def oracle_params(cases: Mapping[str, Case], differs: Mapping[str, str] | None = None) -> list[Any]:
    """``pytest.param(body, returns, steps)`` for each case; the cases named in ``differs``
    (where BT.CPP 4.8.2 differs from what aiobt follows) are marked xfail with the reason."""
    differs = differs or {}
    out = []
    for name, (body, returns, rows) in cases.items():
        marks = []
        if name in differs:
            marks.append(pytest.mark.xfail(reason=differs[name], strict=True))
        out.append(pytest.param(body, returns, [row[0] for row in rows], id=name, marks=marks))
    return out


def wrap(body: str) -> str:
    """A whole document whose only tree, ``Main``, has ``body`` as its root."""
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


class Script:
    """The scripted returns of every leaf, and the log of the calls they received."""

    def __init__(self, returns: Mapping[str, str] | None = None) -> None:
        self._returns: dict[str, list[NodeStatus]] = {}
        self._cursor: dict[str, int] = {}
        self.log: list[str] = []
        for name, letters in (returns or {}).items():
            self.set(name, letters)

    def set(self, name: str, letters: str) -> None:
        """Give ``name`` a new script, starting from its first letter."""
        statuses = [LETTERS[letter] for letter in letters.split()]
        if not statuses:
            raise ValueError(f"empty script for {name!r}")
        self._returns[name] = statuses
        self._cursor[name] = 0

    def call(self, name: str, what: str) -> NodeStatus:
        """Log ``name:what`` and return the next status of ``name``."""
        self.log.append(f"{name}:{what}")
        statuses = self._returns.get(name)
        if statuses is None:
            return NodeStatus.SUCCESS
        index = self._cursor[name]
        self._cursor[name] = index + 1
        return statuses[min(index, len(statuses) - 1)]

    def halted(self, name: str) -> None:
        self.log.append(f"{name}:halt")

    def take_log(self) -> str:
        text = " ".join(self.log)
        self.log.clear()
        return text

    def count(self, entry: str) -> int:
        """How many times ``entry`` (e.g. ``"a:start"``) is in the log."""
        return self.log.count(entry)


def leaf_classes(
    script: Script,
) -> tuple[type[aiobt.StatefulActionNode], type[aiobt.ConditionNode], type[aiobt.SyncActionNode]]:
    """The aiobt leaf classes bound to ``script``: a stateful action, a condition and a
    synchronous action, each logging ``name:what`` and returning the next status."""

    class Act(aiobt.StatefulActionNode):
        def on_start(self) -> NodeStatus:
            return script.call(self.name, "start")

        def on_running(self) -> NodeStatus:
            return script.call(self.name, "run")

        def on_halted(self) -> None:
            script.halted(self.name)

    class Cond(aiobt.ConditionNode):
        def tick(self) -> NodeStatus:
            return script.call(self.name, "tick")

    class Sync(aiobt.SyncActionNode):
        def tick(self) -> NodeStatus:
            return script.call(self.name, "tick")

    return Act, Cond, Sync


def make_factory(script: Script) -> aiobt.BehaviorTreeFactory:
    """An aiobt factory with ``Act``, ``Cond`` and ``Sync`` bound to ``script``."""
    Act, Cond, Sync = leaf_classes(script)
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Act", Act)
    factory.register_node_type("Cond", Cond)
    factory.register_node_type("Sync", Sync)
    return factory


def _value(text: str) -> bool | int | str:
    if len(text) >= 2 and text[0] == text[-1] == "'":
        return text[1:-1]
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        return text


def _states(tree: aiobt.Tree) -> str:
    return " ".join(
        f"{node.name}:{_LETTER_OF[node.status]}"
        for node in tree.iter_nodes()
        if node.name[:1].islower()
    )


async def _step(tree: aiobt.Tree, script: Script, step: str) -> str:
    """Run one step on aiobt; the status name of a tick, else ``""``."""
    if step == "tick":
        return (await tree.tick_exactly_once()).name
    if step == "once":
        return (await tree.tick_once()).name
    if step == "halt":
        await tree.halt_tree()
        return ""
    verb, _, argument = step.partition(" ")
    key, _, value = argument.partition("=")
    if verb == "set":
        tree.root_blackboard().set(key, _value(value))
    elif verb == "script":
        script.set(key, value)
    else:
        raise ValueError(f"unknown step {step!r}")
    return ""


async def check_rows(
    body: str,
    returns: Mapping[str, str],
    rows: Sequence[Row],
    blackboard: Mapping[str, str] | None = None,
    factory: aiobt.BehaviorTreeFactory | None = None,
    script: Script | None = None,
) -> None:
    """Build ``body`` on aiobt, run the steps of ``rows`` and check every column of each."""
    script = script if script is not None else Script(returns)
    factory = factory if factory is not None else make_factory(script)
    bb = aiobt.Blackboard.create()
    for key, value in (blackboard or {}).items():
        bb.set(key, _value(value))
    tree = factory.create_tree_from_text(wrap(body), blackboard=bb)
    async with tree:
        for number, (step, result, log, states) in enumerate(rows, start=1):
            where = f"row {number} ({step!r})"
            if result.startswith("!"):
                with pytest.raises(Exception, match=re.escape(result[1:])):
                    await _step(tree, script, step)
                assert script.take_log() == log, where
                return
            assert await _step(tree, script, step) == result, where
            assert script.take_log() == log, where
            if states != "*":
                assert _states(tree) == states, where


async def run_aiobt(
    body: str,
    returns: Mapping[str, str],
    steps: Sequence[str],
    blackboard: Mapping[str, str] | None = None,
) -> list[tuple[str, str]]:
    """``(result, log)`` of every step on aiobt; an error ends the run with ``("!", log)``."""
    script = Script(returns)
    factory = make_factory(script)
    bb = aiobt.Blackboard.create()
    for key, value in (blackboard or {}).items():
        bb.set(key, _value(value))
    tree = factory.create_tree_from_text(wrap(body), blackboard=bb)
    out: list[tuple[str, str]] = []
    async with tree:
        for step in steps:
            try:
                result = await _step(tree, script, step)
            except Exception:
                out.append(("!", script.take_log()))
                break
            out.append((result, script.take_log()))
    return out


def run_oracle(
    body: str,
    returns: Mapping[str, str],
    steps: Sequence[str],
    blackboard: Mapping[str, str] | None = None,
) -> list[tuple[str, str]]:
    """The same as ``run_aiobt``, on BehaviorTree.CPP 4.8.2 (behaviortreepy)."""
    bt: Any = pytest.importorskip("behaviortreepy")
    script = Script(returns)
    on_start, on_running, on_halted, tick = oracle_callbacks(bt, script)
    factory = bt.BehaviorTreeFactory()
    factory.register_simple_stateful_action("Act", on_start, on_running, on_halted)
    factory.register_simple_condition("Cond", tick)
    factory.register_simple_action("Sync", tick)
    bb = bt.Blackboard.create()
    for key, value in (blackboard or {}).items():
        _bt_set(bb, key, _value(value))
    tree = factory.create_tree_from_text(wrap(body), bb)
    out: list[tuple[str, str]] = []
    for step in steps:
        try:
            if step in ("tick", "once"):
                status = tree.tick_exactly_once() if step == "tick" else tree.tick_once()
                result = str(status).rsplit(".", 1)[-1]
            elif step == "halt":
                tree.halt_tree()
                result = ""
            else:
                verb, _, argument = step.partition(" ")
                key, _, value = argument.partition("=")
                if verb == "set":
                    _bt_set(tree.root_blackboard(), key, _value(value))
                else:
                    script.set(key, value)
                result = ""
        except Exception:
            out.append(("!", script.take_log()))
            break
        out.append((result, script.take_log()))
    return out


def oracle_callbacks(bt: Any, script: Script) -> tuple[Callable[..., Any], ...]:
    """``(on_start, on_running, on_halted, tick)`` for behaviortreepy's simple nodes, bound to
    ``script`` like ``leaf_classes`` (leaves are named by ``node.name()``)."""
    to_bt = {status: getattr(bt.NodeStatus, status.name) for status in NodeStatus}

    def on_start(node: Any) -> Any:
        return to_bt[script.call(node.name(), "start")]

    def on_running(node: Any) -> Any:
        return to_bt[script.call(node.name(), "run")]

    def on_halted(node: Any) -> None:
        script.halted(node.name())

    def tick(node: Any) -> Any:
        return to_bt[script.call(node.name(), "tick")]

    return on_start, on_running, on_halted, tick


def _bt_set(bb: Any, key: str, value: bool | int | str) -> None:
    if isinstance(value, bool):
        bb.set_bool(key, value)
    elif isinstance(value, int):
        bb.set_int(key, value)
    else:
        bb.set_string(key, value)


async def assert_matches_oracle(
    body: str,
    returns: Mapping[str, str],
    steps: Sequence[str],
    blackboard: Mapping[str, str] | None = None,
) -> None:
    """The same ``(result, log)`` per step on aiobt and on BehaviorTree.CPP 4.8.2."""
    expected = run_oracle(body, returns, steps, blackboard)
    got = await run_aiobt(body, returns, steps, blackboard)
    assert got == expected
