"""A halted action's cleanup and ``_onHalted`` are over before the tick goes on: the same
trees on aiobt (a coroutine action) and on BehaviorTree.CPP 4.8.2 (a stateful action), one
per way of halting a RUNNING node, statuses per step and the blackboard compared.

``Survey`` stays RUNNING until halted. Its cleanup writes ``cleaned := true`` (aiobt: the
coroutine's ``finally``, after a shielded await; BT.CPP: ``on_halted``); its ``_onHalted``
writes ``aborted := true``. The node ticked right after the halt, in the same tick, copies
both (``seen_*``): they must be true when it runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import anyio
import pytest

import aiobt

pytestmark = pytest.mark.oracle

SURVEY = '<Survey _onHalted="aborted := true"/>'
#: Ticked after the halt: what it sees of the cleanup and of _onHalted.
REPORT = '<Script code="seen_aborted := aborted; seen_cleaned := cleaned"/>'
INITIAL = {"go": True, "aborted": False, "cleaned": False, "seen_aborted": False}


@dataclass
class Case:
    id: str
    body: str
    #: "tick", "stop" (go := false), "sleep MS", "halt"
    steps: tuple[str, ...] = ("tick", "stop", "tick")
    mode: str = "'a'"
    extra: dict[str, Any] = field(default_factory=dict)


CASES = [
    Case(
        "issue-tree-reactive-sequence",
        f"<Sequence><ForceSuccess><ReactiveSequence><ScriptCondition code='go'/>{SURVEY}"
        "</ReactiveSequence></ForceSuccess>"
        '<Script code="reported := aborted" _skipIf="!aborted"/>' + REPORT + "</Sequence>",
        extra={"reported": False},
    ),
    Case(
        "reactive-fallback",
        f"<Sequence><ReactiveFallback><ScriptCondition code='!go'/>{SURVEY}</ReactiveFallback>"
        f"{REPORT}</Sequence>",
    ),
    Case(
        "while-turning-false",
        f'<Sequence><Survey _while="go" _onHalted="aborted := true"/>{REPORT}</Sequence>',
    ),
    Case(
        "while-do-else-switching-branch",
        f"<Sequence><ForceSuccess><WhileDoElse><ScriptCondition code='go'/>{SURVEY}{REPORT}"
        "</WhileDoElse></ForceSuccess></Sequence>",
    ),
    Case(
        "switch-changing-case",
        f"<Switch2 variable='{{mode}}' case_1='a' case_2='b'>{SURVEY}{REPORT}<AlwaysFailure/>"
        "</Switch2>",
        steps=("tick", "mode b", "tick"),
    ),
    Case(
        "if-then-else-halted-by-a-reactive-parent",
        f"<Sequence><ForceSuccess><ReactiveSequence><ScriptCondition code='go'/>"
        f"<IfThenElse><AlwaysSuccess/>{SURVEY}<AlwaysFailure/></IfThenElse>"
        f"</ReactiveSequence></ForceSuccess>{REPORT}</Sequence>",
    ),
    Case(
        "parallel-finishing",
        f"<Sequence><Parallel success_count='1' failure_count='2'>{SURVEY}"
        "<Precondition if='!go' else='RUNNING'><AlwaysSuccess/></Precondition>"
        f"</Parallel>{REPORT}</Sequence>",
    ),
    Case(
        "timeout-then-fallback-next-child",
        f"<Fallback><Timeout msec='30'>{SURVEY}</Timeout>{REPORT}</Fallback>",
        steps=("tick", "sleep 120", "tick"),
    ),
    Case("halt-tree", f"<Sequence>{SURVEY}{REPORT}</Sequence>", steps=("tick", "halt")),
]


def _initial(case: Case) -> dict[str, Any]:
    values = {**INITIAL, "seen_cleaned": False, "mode": "a", **case.extra}
    return values


def _wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


async def run_aiobt(case: Case) -> tuple[list[str], dict[str, Any]]:
    factory = aiobt.BehaviorTreeFactory()

    async def survey(node: Any) -> bool:
        try:
            await anyio.sleep_forever()
        finally:
            with anyio.CancelScope(shield=True):
                await anyio.sleep(0.01)  # a cleanup that takes the event loop's time
            node.config.blackboard.set("cleaned", True)
        return True

    factory.register_simple_action("Survey", survey)
    bb = aiobt.Blackboard.create()
    for key, value in _initial(case).items():
        bb.set(key, value)
    tree = factory.create_tree_from_text(_wrap(case.body), blackboard=bb)
    results: list[str] = []
    async with tree:
        for step in case.steps:
            verb, _, argument = step.partition(" ")
            if verb == "tick":
                results.append((await tree.tick_exactly_once()).name)
            elif verb == "stop":
                bb.set("go", False)
            elif verb == "mode":
                bb.set("mode", argument)
            elif verb == "sleep":
                await anyio.sleep(int(argument) / 1000)
            else:
                await tree.halt_tree()
    return results, {key: bb.get(key) for key in _initial(case)}


def run_btcpp(bt: Any, case: Case) -> tuple[list[str], dict[str, Any]]:
    holder: dict[str, Any] = {}
    running = bt.NodeStatus.RUNNING

    def on_halted(node: Any) -> None:
        holder["bb"].set_bool("cleaned", True)

    factory = bt.BehaviorTreeFactory()
    factory.register_simple_stateful_action(
        "Survey", lambda node: running, lambda node: running, on_halted
    )
    bb = bt.Blackboard.create()
    for key, value in _initial(case).items():
        if isinstance(value, bool):
            bb.set_bool(key, value)
        else:
            bb.set_string(key, value)
    tree = factory.create_tree_from_text(_wrap(case.body), bb)
    holder["bb"] = bb
    results: list[str] = []
    for step in case.steps:
        verb, _, argument = step.partition(" ")
        if verb == "tick":
            results.append(str(tree.tick_exactly_once()).rsplit(".", 1)[-1])
        elif verb == "stop":
            bb.set_bool("go", False)
        elif verb == "mode":
            bb.set_string("mode", argument)
        elif verb == "sleep":
            time.sleep(int(argument) / 1000)
        else:
            tree.halt_tree()
    values: dict[str, Any] = {}
    for key, value in _initial(case).items():
        values[key] = bb.get_bool(key) if isinstance(value, bool) else bb.get_string(key)
    return results, values


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


@pytest.mark.parametrize("case", CASES, ids=[case.id for case in CASES])
async def test_the_next_node_sees_the_halt_done_as_in_btcpp(bt: Any, case: Case) -> None:
    theirs = run_btcpp(bt, case)
    mine = await run_aiobt(case)
    assert mine == theirs
    # Each tree ticks a node after the halt, in the same tick, that saw the halt done.
    values = mine[1]
    if case.id != "halt-tree":
        assert values["seen_aborted"] is True
        assert values["seen_cleaned"] is True
    assert values["aborted"] is True
    assert values["cleaned"] is True
