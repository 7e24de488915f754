"""ParallelAll, tick by tick (aiobt/nodes/controls/parallel_all_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import ParallelAllNode

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params


def pall(attributes: str, children: str) -> str:
    return f'<ParallelAll name="pa" {attributes}>{children}</ParallelAll>'


CASES: dict[str, Case] = {
    "waits-for-every-child-completed-ones-not-reticked": (
        pall("", '<Act name="a"/><Cond name="f"/>'),
        {"a": "R R S", "f": "F"},
        [
            ("tick", "RUNNING", "a:start f:tick", "pa:R a:R f:F"),
            ("tick", "RUNNING", "a:run", "pa:R a:R f:F"),
            ("tick", "FAILURE", "a:run", "pa:I a:I f:I"),
        ],
    ),
    "a-failure-does-not-halt-the-others": (
        pall("", '<Cond name="f"/><Act name="a"/>'),
        {"a": "R S", "f": "F"},
        [
            ("tick", "RUNNING", "f:tick a:start", "pa:R f:F a:R"),
            ("tick", "FAILURE", "a:run", "pa:I f:I a:I"),
        ],
    ),
    "fewer-failures-than-max-failures-succeeds": (
        pall('max_failures="2"', '<Act name="a"/><Cond name="f"/>'),
        {"a": "R S", "f": "F"},
        [
            ("tick", "RUNNING", "a:start f:tick", "pa:R a:R f:F"),
            ("tick", "SUCCESS", "a:run", "pa:I a:I f:I"),
        ],
    ),
    "minus-one-fails-when-every-child-failed": (
        pall('max_failures="-1"', '<Cond name="f1"/><Cond name="f2"/>'),
        {"f1": "F", "f2": "F"},
        [("tick", "FAILURE", "f1:tick f2:tick", "pa:I f1:I f2:I")],
    ),
    "minus-one-succeeds-when-one-child-succeeded": (
        pall('max_failures="-1"', '<Cond name="f1"/><Sync name="s"/>'),
        {"f1": "F"},
        [("tick", "SUCCESS", "f1:tick s:tick", "pa:I f1:I s:I")],
    ),
    "zero-always-fails": (
        pall('max_failures="0"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "FAILURE", "a:tick b:tick", "pa:I a:I b:I")],
    ),
    "threshold-above-children-is-a-logic-error": (
        pall('max_failures="3"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "!Number of children is less than threshold. Can never fail.", "", "")],
    ),
    "all-skipped-gives-skipped": (
        pall("", '<Sync name="a" _skipIf="true"/><Sync name="b" _skipIf="true"/>'),
        {},
        [("tick", "SKIPPED", "", "pa:I a:I b:I")],
    ),
    "skipped-child-counts-as-done": (
        pall("", '<Sync name="a" _skipIf="true"/><Act name="b"/>'),
        {"b": "R S"},
        [
            ("tick", "RUNNING", "b:start", "pa:R a:I b:R"),
            ("tick", "SUCCESS", "b:run", "pa:I a:I b:I"),
        ],
    ),
    "skipped-and-failed": (
        pall("", '<Sync name="a" _skipIf="true"/><Cond name="b"/>'),
        {"b": "F"},
        [("tick", "FAILURE", "b:tick", "pa:I a:I b:I")],
    ),
    "skipped-child-ticked-again-next-tick": (
        pall("", '<Cond name="a" _skipIf="sk"/><Act name="b"/>'),
        {"a": "F", "b": "R S"},
        [
            ("set sk=true", "", "", "pa:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "pa:R a:I b:R"),
            ("set sk=false", "", "", "pa:R a:I b:R"),
            ("tick", "FAILURE", "a:tick b:run", "pa:I a:I b:I"),
        ],
    ),
    "idle-child-is-a-logic-error": (
        pall("", '<Sync name="a"/><Cond name="b"/>'),
        {"b": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick b:tick", "")],
    ),
    "port-read-on-every-tick": (
        pall('max_failures="{mf}"', '<Cond name="f"/><Act name="a"/>'),
        {"f": "F", "a": "R S"},
        [
            ("set mf=1", "", "", "pa:I f:I a:I"),
            ("tick", "RUNNING", "f:tick a:start", "pa:R f:F a:R"),
            ("set mf=2", "", "", "pa:R f:F a:R"),
            ("tick", "SUCCESS", "a:run", "pa:I f:I a:I"),
        ],
    ),
    "unreadable-max-failures": (
        pall('max_failures="{missing}"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "!Missing parameter [max_failures] in ParallelNode", "", "")],
    ),
    "halt-forgets-completed-children": (
        pall("", '<Act name="a"/><Cond name="b"/>'),
        {"a": "R", "b": "F"},
        [
            ("tick", "RUNNING", "a:start b:tick", "pa:R a:R b:F"),
            ("halt", "", "a:halt", "pa:I a:I b:I"),
            ("tick", "RUNNING", "a:start b:tick", "pa:R a:R b:F"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_parallel_all(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


def test_ports_and_defaults() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("ParallelAll")
    assert registration is not None
    assert registration.node_class is ParallelAllNode
    ports = {p.name: (p.type, p.default) for p in registration.manifest.ports}
    assert ports == {"max_failures": (int, 1)}


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_parallel_all_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
