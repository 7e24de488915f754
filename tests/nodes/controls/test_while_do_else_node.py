"""WhileDoElse, tick by tick (aiobt/nodes/controls/while_do_else_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import WhileDoElseNode

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params


def wde(children: str) -> str:
    return f'<WhileDoElse name="wde">{children}</WhileDoElse>'


CASES: dict[str, Case] = {
    "condition-ticked-on-every-tick": (
        wde('<Cond name="c"/><Act name="a"/><Sync name="e"/>'),
        {"a": "R R S"},
        [
            ("tick", "RUNNING", "c:tick a:start", "wde:R c:S a:R e:I"),
            ("tick", "RUNNING", "c:tick a:run", "wde:R c:S a:R e:I"),
            ("tick", "SUCCESS", "c:tick a:run", "wde:I c:I a:I e:I"),
        ],
    ),
    "two-children-condition-failure-fails": (
        wde('<Cond name="c"/><Sync name="t"/>'),
        {"c": "F"},
        [("tick", "FAILURE", "c:tick", "wde:I c:I t:I")],
    ),
    "condition-failure-ticks-else": (
        wde('<Cond name="c"/><Sync name="t"/><Sync name="e"/>'),
        {"c": "F"},
        [("tick", "SUCCESS", "c:tick e:tick", "wde:I c:I t:I e:I")],
    ),
    "condition-change-halts-the-running-branch": (
        wde('<Cond name="c"/><Act name="a"/><Act name="b"/>'),
        {"a": "R", "b": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "wde:R c:S a:R b:I"),
            ("script c=F", "", "", "wde:R c:S a:R b:I"),
            ("tick", "RUNNING", "c:tick a:halt b:start", "wde:R c:F a:I b:R"),
            ("script c=S", "", "", "wde:R c:F a:I b:R"),
            ("tick", "RUNNING", "c:tick b:halt a:start", "wde:R c:S a:R b:I"),
        ],
    ),
    "running-condition-leaves-the-branches-as-they-are": (
        wde('<Cond name="c"/><Act name="a"/>'),
        {"c": "S R S", "a": "R R S"},
        [
            ("tick", "RUNNING", "c:tick a:start", "wde:R c:S a:R"),
            ("tick", "RUNNING", "c:tick", "wde:R c:R a:R"),
            ("tick", "RUNNING", "c:tick a:run", "wde:R c:S a:R"),
            ("tick", "SUCCESS", "c:tick a:run", "wde:I c:I a:I"),
        ],
    ),
    "stateful-running-condition": (
        wde('<Act name="c"/><Sync name="t"/>'),
        {"c": "R R S"},
        [
            ("tick", "RUNNING", "c:start", "wde:R c:R t:I"),
            ("tick", "RUNNING", "c:run", "wde:R c:R t:I"),
            ("tick", "SUCCESS", "c:run t:tick", "wde:I c:I t:I"),
        ],
    ),
    "skipped-condition-is-refused-as-idle": (
        wde('<Sync name="c" _skipIf="true"/><Sync name="t"/>'),
        {},
        [("tick", "!you are not allowed to set manually the status to IDLE", "", "")],
    ),
    "skipped-do-branch-gives-skipped": (
        wde('<Sync name="c"/><Sync name="t" _skipIf="true"/>'),
        {},
        [("tick", "SKIPPED", "c:tick", "wde:I c:I t:I")],
    ),
    "skipped-else-branch-gives-skipped": (
        wde('<Cond name="c"/><Sync name="t"/><Sync name="e" _skipIf="true"/>'),
        {"c": "F"},
        [("tick", "SKIPPED", "c:tick", "wde:I c:I t:I e:I")],
    ),
    "branch-failure-is-returned": (
        wde('<Sync name="c"/><Cond name="t"/>'),
        {"t": "F"},
        [("tick", "FAILURE", "c:tick t:tick", "wde:I c:I t:I")],
    ),
    "one-child-is-a-logic-error": (
        wde('<Sync name="c"/>'),
        {},
        [("tick", "!WhileDoElseNode must have either 2 or 3 children", "", "")],
    ),
    "four-children-is-a-logic-error": (
        wde('<Sync name="c"/><Sync name="t"/><Sync name="e"/><Sync name="x"/>'),
        {},
        [("tick", "!WhileDoElseNode must have either 2 or 3 children", "", "")],
    ),
    "halt-halts-the-running-branch": (
        wde('<Sync name="c"/><Act name="a"/>'),
        {"a": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "wde:R c:S a:R"),
            ("halt", "", "a:halt", "wde:I c:I a:I"),
            ("tick", "RUNNING", "c:tick a:start", "wde:R c:S a:R"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_while_do_else(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


def test_registration_id() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("WhileDoElse")
    assert registration is not None
    assert registration.node_class is WhileDoElseNode
    assert registration.manifest.ports == ()


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_while_do_else_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
