"""IfThenElse, tick by tick (aiobt/nodes/controls/if_then_else_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import IfThenElseNode

from ._helpers import (
    Case,
    Row,
    assert_matches_oracle,
    check_rows,
    oracle_params,
    params,
    run_oracle,
)


def ite(children: str) -> str:
    return f'<IfThenElse name="ite">{children}</IfThenElse>'


CASES: dict[str, Case] = {
    "condition-success-ticks-then-in-same-tick": (
        ite('<Sync name="c"/><Act name="a"/><Sync name="e"/>'),
        {"a": "R R S"},
        [
            ("tick", "RUNNING", "c:tick a:start", "ite:R c:S a:R e:I"),
            ("tick", "RUNNING", "a:run", "ite:R c:S a:R e:I"),
            ("tick", "SUCCESS", "a:run", "ite:I c:I a:I e:I"),
        ],
    ),
    "condition-failure-ticks-else-in-same-tick": (
        ite('<Cond name="c"/><Sync name="t"/><Cond name="e"/>'),
        {"c": "F", "e": "F"},
        [("tick", "FAILURE", "c:tick e:tick", "ite:I c:I t:I e:I")],
    ),
    "two-children-condition-failure-fails-and-resets": (
        ite('<Cond name="c"/><Sync name="t"/>'),
        {"c": "F"},
        [
            ("tick", "FAILURE", "c:tick", "ite:I c:I t:I"),
            ("tick", "FAILURE", "c:tick", "ite:I c:I t:I"),
        ],
    ),
    "two-children-failed-stateful-condition-is-started-again": (
        "<Sequence>" + ite('<Act name="c"/><Sync name="t"/>') + "</Sequence>",
        {"c": "R F R S"},
        [
            ("tick", "RUNNING", "c:start", "ite:R c:R t:I"),
            ("tick", "FAILURE", "c:run", "ite:I c:I t:I"),
            ("tick", "RUNNING", "c:start", "ite:R c:R t:I"),
            ("tick", "SUCCESS", "c:run t:tick", "ite:I c:I t:I"),
        ],
    ),
    "running-condition-ticked-again": (
        ite('<Act name="c"/><Sync name="t"/>'),
        {"c": "R S"},
        [
            ("tick", "RUNNING", "c:start", "ite:R c:R t:I"),
            ("tick", "SUCCESS", "c:run t:tick", "ite:I c:I t:I"),
        ],
    ),
    "not-reactive-condition-not-reticked-while-branch-runs": (
        ite('<Cond name="c"/><Act name="a"/><Act name="b"/>'),
        {"a": "R R S", "b": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "ite:R c:S a:R b:I"),
            ("script c=F", "", "", "ite:R c:S a:R b:I"),
            ("tick", "RUNNING", "a:run", "ite:R c:S a:R b:I"),
            ("tick", "SUCCESS", "a:run", "ite:I c:I a:I b:I"),
            ("tick", "RUNNING", "c:tick b:start", "ite:R c:F a:I b:R"),
        ],
    ),
    "skipped-condition-is-an-error": (
        ite('<Sync name="c" _skipIf="true"/><Sync name="t"/>'),
        {},
        [("tick", "!Something unexpected happened in IfThenElseNode", "", "")],
    ),
    "idle-condition-is-an-error": (
        ite('<Cond name="c"/><Sync name="t"/>'),
        {"c": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "c:tick", "")],
    ),
    "skipped-then-branch-gives-skipped": (
        ite('<Sync name="c"/><Sync name="t" _skipIf="true"/>'),
        {},
        [("tick", "SKIPPED", "c:tick", "ite:I c:I t:I")],
    ),
    "skipped-else-branch-gives-skipped": (
        ite('<Cond name="c"/><Sync name="t"/><Sync name="e" _skipIf="true"/>'),
        {"c": "F"},
        [("tick", "SKIPPED", "c:tick", "ite:I c:I t:I e:I")],
    ),
    "branch-failure-is-returned": (
        ite('<Sync name="c"/><Cond name="t"/>'),
        {"t": "F"},
        [("tick", "FAILURE", "c:tick t:tick", "ite:I c:I t:I")],
    ),
    "one-child-is-a-logic-error": (
        ite('<Sync name="c"/>'),
        {},
        [("tick", "!IfThenElseNode must have either 2 or 3 children", "", "")],
    ),
    "four-children-is-a-logic-error": (
        ite('<Sync name="c"/><Sync name="t"/><Sync name="e"/><Sync name="x"/>'),
        {},
        [("tick", "!IfThenElseNode must have either 2 or 3 children", "", "")],
    ),
    "halt-restarts-at-the-condition": (
        ite('<Sync name="c"/><Act name="a"/>'),
        {"a": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "ite:R c:S a:R"),
            ("halt", "", "a:halt", "ite:I c:I a:I"),
            ("tick", "RUNNING", "c:tick a:start", "ite:R c:S a:R"),
        ],
    ),
}

#: Where BT.CPP 4.8.2 (and 4.10) differ from what aiobt does on purpose.
DIFFERS = {
    "two-children-failed-stateful-condition-is-started-again": (
        "deliberate difference (docs/differences.md): BT.CPP leaves the failed condition "
        "FAILURE, so the stateful condition returns that stored FAILURE without on_start"
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_if_then_else(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


def test_registration_id() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("IfThenElse")
    assert registration is not None
    assert registration.node_class is IfThenElseNode
    assert registration.manifest.ports == ()


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES, DIFFERS))
async def test_if_then_else_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)


@pytest.mark.oracle
async def test_oracle_keeps_the_failed_condition() -> None:
    """BT.CPP's side of the deliberate difference: the stateful condition is not restarted."""
    steps = ["tick", "tick", "tick", "tick"]
    body, returns, _ = CASES["two-children-failed-stateful-condition-is-started-again"]
    assert run_oracle(body, returns, steps) == [
        ("RUNNING", "c:start"),
        ("FAILURE", "c:run"),
        ("FAILURE", ""),
        ("FAILURE", ""),
    ]
