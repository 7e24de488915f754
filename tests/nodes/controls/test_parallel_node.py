"""Parallel, tick by tick (aiobt/nodes/controls/parallel_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import ParallelNode
from aiobt.nodes.controls.parallel_node import resolve_threshold

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params


def par(attributes: str, children: str) -> str:
    return f'<Parallel name="par" {attributes}>{children}</Parallel>'


CASES: dict[str, Case] = {
    "default-waits-for-every-child-completed-ones-not-reticked": (
        par("", '<Act name="a"/><Sync name="b"/>'),
        {"a": "R R S"},
        [
            ("tick", "RUNNING", "a:start b:tick", "par:R a:R b:S"),
            ("tick", "RUNNING", "a:run", "par:R a:R b:S"),
            ("tick", "SUCCESS", "a:run", "par:I a:I b:I"),
        ],
    ),
    "success-threshold-halts-running-children": (
        par('success_count="1" failure_count="1"', '<Act name="a"/><Sync name="b"/>'),
        {"a": "R"},
        [
            ("tick", "SUCCESS", "a:start b:tick a:halt", "par:I a:I b:I"),
            ("tick", "SUCCESS", "a:start b:tick a:halt", "par:I a:I b:I"),
        ],
    ),
    "default-one-failure-fails-and-halts": (
        par("", '<Act name="a"/><Cond name="b"/>'),
        {"a": "R", "b": "F"},
        [("tick", "FAILURE", "a:start b:tick a:halt", "par:I a:I b:I")],
    ),
    "failure-when-success-becomes-impossible": (
        par('failure_count="2"', '<Act name="a"/><Cond name="b"/>'),
        {"a": "R", "b": "F"},
        [("tick", "FAILURE", "a:start b:tick a:halt", "par:I a:I b:I")],
    ),
    "success-reached-while-a-failed-child-is-completed": (
        par(
            'success_count="1" failure_count="2"',
            '<Act name="a1"/><Cond name="f"/><Act name="a2"/>',
        ),
        {"a1": "R S", "f": "F", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start f:tick a2:start", "par:R a1:R f:F a2:R"),
            ("tick", "SUCCESS", "a1:run a2:halt", "par:I a1:I f:I a2:I"),
        ],
    ),
    "thresholds-checked-after-every-child": (
        par(
            'success_count="2" failure_count="2"',
            '<Act name="a1"/><Cond name="f"/><Act name="a2"/>',
        ),
        {"a1": "R R S", "f": "F", "a2": "R R S"},
        [
            ("tick", "RUNNING", "a1:start f:tick a2:start", "par:R a1:R f:F a2:R"),
            ("tick", "RUNNING", "a1:run a2:run", "par:R a1:R f:F a2:R"),
            ("tick", "SUCCESS", "a1:run a2:run", "par:I a1:I f:I a2:I"),
        ],
    ),
    "too-many-success-needed-is-a-logic-error": (
        par('success_count="3"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "!Number of children is less than threshold. Can never succeed.", "", "")],
    ),
    "too-many-failures-needed-is-a-logic-error": (
        par('failure_count="3"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "!Number of children is less than threshold. Can never fail.", "", "")],
    ),
    "failure-count-zero-fails-after-the-first-child": (
        par('failure_count="0"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "FAILURE", "a:tick", "par:I a:I b:I")],
    ),
    "success-count-zero-succeeds-after-the-first-child": (
        par('success_count="0"', '<Act name="a"/><Sync name="b"/>'),
        {"a": "R"},
        [("tick", "SUCCESS", "a:start a:halt", "par:I a:I b:I")],
    ),
    "negative-success-count-counts-from-the-end": (
        par('success_count="-2"', '<Act name="a1"/><Sync name="b"/><Act name="a2"/>'),
        {"a1": "R R S", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start b:tick a2:start", "par:R a1:R b:S a2:R"),
            ("tick", "RUNNING", "a1:run a2:run", "par:R a1:R b:S a2:R"),
            ("tick", "SUCCESS", "a1:run a2:halt", "par:I a1:I b:I a2:I"),
        ],
    ),
    "negative-failure-count-counts-from-the-end": (
        par('failure_count="-1"', '<Cond name="f1"/><Cond name="f2"/><Act name="a"/>'),
        {"f1": "F", "f2": "F"},
        [("tick", "FAILURE", "f1:tick", "par:I f1:I f2:I a:I")],
    ),
    "success-count-below-minus-count-is-zero": (
        par('success_count="-5"', '<Act name="a"/><Sync name="b"/>'),
        {"a": "R"},
        [("tick", "SUCCESS", "a:start a:halt", "par:I a:I b:I")],
    ),
    "success-count-one-two-failures": (
        par('success_count="1"', '<Cond name="f1"/><Cond name="f2"/>'),
        {"f1": "F", "f2": "F"},
        [("tick", "FAILURE", "f1:tick", "par:I f1:I f2:I")],
    ),
    "impossible-success-after-the-second-failure": (
        par(
            'success_count="2" failure_count="3"',
            '<Cond name="f1"/><Cond name="f2"/><Act name="a"/>',
        ),
        {"f1": "F", "f2": "F"},
        [("tick", "FAILURE", "f1:tick f2:tick", "par:I f1:I f2:I a:I")],
    ),
    "all-skipped-default-is-success": (
        par("", '<Sync name="a" _skipIf="true"/><Sync name="b" _skipIf="true"/>'),
        {},
        [("tick", "SUCCESS", "", "par:I a:I b:I")],
    ),
    "all-skipped-positive-success-count-is-skipped": (
        par('success_count="1"', '<Sync name="a" _skipIf="true"/><Sync name="b" _skipIf="true"/>'),
        {},
        [("tick", "SKIPPED", "", "par:I a:I b:I")],
    ),
    "all-skipped-success-count-two-is-skipped": (
        par('success_count="2"', '<Sync name="a" _skipIf="true"/><Sync name="b" _skipIf="true"/>'),
        {},
        [("tick", "SKIPPED", "", "par:I a:I b:I")],
    ),
    "skipped-child-ticked-again-next-tick": (
        par('success_count="2"', '<Sync name="a" _skipIf="sk"/><Act name="b"/>'),
        {"b": "R S"},
        [
            ("set sk=true", "", "", "par:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "par:R a:I b:R"),
            ("set sk=false", "", "", "par:R a:I b:R"),
            ("tick", "SUCCESS", "a:tick b:run", "par:I a:I b:I"),
        ],
    ),
    "skipped-children-count-toward-negative-success-count": (
        par("", '<Sync name="a" _skipIf="true"/><Act name="b"/>'),
        {"b": "R S"},
        [
            ("tick", "RUNNING", "b:start", "par:R a:I b:R"),
            ("tick", "SUCCESS", "b:run", "par:I a:I b:I"),
        ],
    ),
    "skipped-and-failed-default": (
        par("", '<Sync name="a" _skipIf="true"/><Cond name="b"/>'),
        {"b": "F"},
        [("tick", "FAILURE", "b:tick", "par:I a:I b:I")],
    ),
    "idle-child-is-a-logic-error": (
        par("", '<Sync name="a"/><Cond name="b"/>'),
        {"b": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick b:tick", "")],
    ),
    "ports-read-on-every-tick": (
        par('success_count="{sc}"', '<Act name="a"/><Sync name="b"/>'),
        {"a": "R"},
        [
            ("set sc=2", "", "", "par:I a:I b:I"),
            ("tick", "RUNNING", "a:start b:tick", "par:R a:R b:S"),
            ("set sc=1", "", "", "par:R a:R b:S"),
            ("tick", "SUCCESS", "a:run a:halt", "par:I a:I b:I"),
        ],
    ),
    "unreadable-success-count": (
        par('success_count="{missing}"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "!Missing parameter [success_count] in ParallelNode", "", "")],
    ),
    "unreadable-failure-count": (
        par('failure_count="{missing}"', '<Sync name="a"/><Sync name="b"/>'),
        {},
        [("tick", "!Missing parameter [failure_count] in ParallelNode", "", "")],
    ),
    "halt-forgets-completed-children": (
        par("", '<Act name="a"/><Sync name="b"/>'),
        {"a": "R"},
        [
            ("tick", "RUNNING", "a:start b:tick", "par:R a:R b:S"),
            ("halt", "", "a:halt", "par:I a:I b:I"),
            ("tick", "RUNNING", "a:start b:tick", "par:R a:R b:S"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_parallel(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


@pytest.mark.parametrize(
    ("value", "count", "expected"),
    [(-1, 3, 3), (-2, 3, 2), (-3, 3, 1), (-4, 3, 0), (-9, 3, 0), (0, 3, 0), (2, 3, 2), (5, 3, 5)],
)
def test_resolve_threshold_counts_negative_values_from_the_end(
    value: int, count: int, expected: int
) -> None:
    assert resolve_threshold(value, count) == expected


def test_ports_and_defaults() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("Parallel")
    assert registration is not None
    assert registration.node_class is ParallelNode
    ports = {p.name: (p.type, p.default) for p in registration.manifest.ports}
    assert ports == {"success_count": (int, -1), "failure_count": (int, 1)}


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_parallel_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
