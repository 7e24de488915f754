"""TryCatch, tick by tick (aiobt/nodes/controls/try_catch_node.py).

TryCatch is new in BT.CPP 4.9; the oracle (4.8.2) does not know it, so the differential
runs are expected to fail there and the tables follow the spec (§5.10, verified on 4.10).
"""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import TryCatchNode
from aiobt.nodes.leaf import SyncActionNode
from aiobt.nodes.tree_node import NodeConfig

from ._helpers import (
    Case,
    Row,
    assert_matches_oracle,
    check_rows,
    oracle_params,
    params,
    wrap,
)


def tc(children: str, attributes: str = "") -> str:
    return f'<TryCatch name="tc" {attributes}>{children}</TryCatch>'


CASES: dict[str, Case] = {
    "try-block-success-skips-the-catch-child": (
        tc('<Sync name="a"/><Sync name="b"/><Sync name="catch"/>'),
        {},
        [("tick", "SUCCESS", "a:tick b:tick", "tc:I a:I b:I catch:I")],
    ),
    "running-try-child-ticked-again": (
        tc('<Sync name="a"/><Act name="b"/><Sync name="catch"/>'),
        {"b": "R R S"},
        [
            ("tick", "RUNNING", "a:tick b:start", "tc:R a:S b:R catch:I"),
            ("tick", "RUNNING", "b:run", "tc:R a:S b:R catch:I"),
            ("tick", "SUCCESS", "b:run", "tc:I a:I b:I catch:I"),
        ],
    ),
    "failure-ticks-the-catch-child-in-the-same-tick": (
        tc('<Sync name="a"/><Cond name="b"/><Sync name="c"/><Act name="catch"/>'),
        {"b": "F", "catch": "R S R"},
        [
            ("tick", "RUNNING", "a:tick b:tick catch:start", "tc:R a:I b:I c:I catch:R"),
            ("tick", "FAILURE", "catch:run", "tc:I a:I b:I c:I catch:I"),
            ("tick", "RUNNING", "a:tick b:tick catch:start", "tc:R a:I b:I c:I catch:R"),
        ],
    ),
    "failure-is-returned-whatever-the-catch-child-returns": (
        tc('<Cond name="a"/><Sync name="catch"/>'),
        {"a": "F"},
        [("tick", "FAILURE", "a:tick catch:tick", "tc:I a:I catch:I")],
    ),
    "failing-catch-child-gives-failure": (
        tc('<Cond name="a"/><Cond name="catch"/>'),
        {"a": "F", "catch": "F"},
        [("tick", "FAILURE", "a:tick catch:tick", "tc:I a:I catch:I")],
    ),
    "skipped-catch-child-gives-failure": (
        tc('<Cond name="a"/><Sync name="catch" _skipIf="true"/>'),
        {"a": "F"},
        [("tick", "FAILURE", "a:tick", "tc:I a:I catch:I")],
    ),
    "failure-after-a-running-try-child-halts-nothing-else": (
        tc('<Act name="a"/><Cond name="b"/><Sync name="catch"/>'),
        {"a": "R S", "b": "F"},
        [
            ("tick", "RUNNING", "a:start", "tc:R a:R b:I catch:I"),
            ("tick", "FAILURE", "a:run b:tick catch:tick", "tc:I a:I b:I catch:I"),
        ],
    ),
    "all-try-children-skipped-gives-skipped": (
        tc('<Sync name="a" _skipIf="true"/><Sync name="catch"/>'),
        {},
        [("tick", "SKIPPED", "", "tc:I a:I catch:I")],
    ),
    "skipped-try-child-passed-over": (
        tc('<Sync name="a" _skipIf="true"/><Sync name="b"/><Sync name="catch"/>'),
        {},
        [("tick", "SUCCESS", "b:tick", "tc:I a:I b:I catch:I")],
    ),
    "skip-count-runs-over-the-ticks-of-one-run": (
        tc('<Sync name="a" _skipIf="true"/><Act name="b" _while="w"/><Sync name="catch"/>'),
        {"b": "R"},
        [
            ("set w=true", "", "", "tc:I a:I b:I catch:I"),
            ("tick", "RUNNING", "b:start", "tc:R a:I b:R catch:I"),
            ("set w=false", "", "", "tc:R a:I b:R catch:I"),
            ("tick", "SKIPPED", "b:halt", "tc:I a:I b:I catch:I"),
        ],
    ),
    "idle-try-child-is-a-logic-error": (
        tc('<Cond name="a"/><Sync name="catch"/>'),
        {"a": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick", "")],
    ),
    "halt-without-catch-on-halt-does-not-tick-the-catch-child": (
        tc('<Act name="a"/><Sync name="catch"/>'),
        {"a": "R"},
        [
            ("tick", "RUNNING", "a:start", "tc:R a:R catch:I"),
            ("halt", "", "a:halt", "tc:I a:I catch:I"),
            ("tick", "RUNNING", "a:start", "tc:R a:R catch:I"),
        ],
    ),
    "catch-on-halt-ticks-the-catch-child-once": (
        tc('<Sync name="a"/><Act name="b"/><Sync name="catch"/>', 'catch_on_halt="true"'),
        {"b": "R"},
        [
            ("tick", "RUNNING", "a:tick b:start", "tc:R a:S b:R catch:I"),
            ("halt", "", "b:halt catch:tick", "tc:I a:I b:I catch:I"),
            ("tick", "RUNNING", "a:tick b:start", "tc:R a:S b:R catch:I"),
        ],
    ),
    "catch-on-halt-halts-a-running-catch-child": (
        tc('<Act name="a"/><Act name="catch"/>', 'catch_on_halt="true"'),
        {"a": "R", "catch": "R"},
        [
            ("tick", "RUNNING", "a:start", "tc:R a:R catch:I"),
            ("halt", "", "a:halt catch:start catch:halt", "tc:I a:I catch:I"),
        ],
    ),
    "catch-on-halt-not-while-in-the-catch-child": (
        tc('<Cond name="a"/><Act name="catch"/>', 'catch_on_halt="true"'),
        {"a": "F", "catch": "R"},
        [
            ("tick", "RUNNING", "a:tick catch:start", "tc:R a:I catch:R"),
            ("halt", "", "catch:halt", "tc:I a:I catch:I"),
            ("tick", "RUNNING", "a:tick catch:start", "tc:R a:I catch:R"),
        ],
    ),
    "catch-on-halt-from-the-blackboard": (
        tc('<Act name="a"/><Sync name="catch"/>', 'catch_on_halt="{coh}"'),
        {"a": "R"},
        [
            ("set coh=true", "", "", "tc:I a:I catch:I"),
            ("tick", "RUNNING", "a:start", "tc:R a:R catch:I"),
            ("halt", "", "a:halt catch:tick", "tc:I a:I catch:I"),
        ],
    ),
    "unreadable-catch-on-halt-counts-as-false": (
        tc('<Act name="a"/><Sync name="catch"/>', 'catch_on_halt="{missing}"'),
        {"a": "R"},
        [
            ("tick", "RUNNING", "a:start", "tc:R a:R catch:I"),
            ("halt", "", "a:halt", "tc:I a:I catch:I"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_try_catch(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


def test_one_child_is_refused_by_the_loader() -> None:
    factory = aiobt.BehaviorTreeFactory()
    with pytest.raises(aiobt.XMLError, match="The node 'TryCatch' must have at least 2 children"):
        factory.create_tree_from_text(wrap("<TryCatch><AlwaysSuccess/></TryCatch>"))


class _Ok(SyncActionNode):
    def tick(self) -> aiobt.NodeStatus:
        return aiobt.NodeStatus.SUCCESS


def test_one_child_at_tick_time_is_a_logic_error() -> None:
    bb = aiobt.Blackboard.create()
    node = TryCatchNode("tc", NodeConfig(bb))
    node.add_child(_Ok("a", NodeConfig(bb)))
    with pytest.raises(aiobt.NodeExecutionError, match=r"\[tc\]: TryCatch requires at least 2"):
        node.execute_tick()


def test_ports_and_defaults() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("TryCatch")
    assert registration is not None
    assert registration.node_class is TryCatchNode
    ports = {p.name: (p.type, p.default) for p in registration.manifest.ports}
    assert ports == {"catch_on_halt": (bool, False)}


_NOT_IN_4_8 = "TryCatch is new in BT.CPP 4.9: behaviortreepy (4.8.2) does not register it"


@pytest.mark.oracle
@pytest.mark.parametrize(
    ("body", "returns", "steps"), oracle_params(CASES, dict.fromkeys(CASES, _NOT_IN_4_8))
)
async def test_try_catch_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
