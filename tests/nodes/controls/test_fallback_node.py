"""Fallback and AsyncFallback, tick by tick (aiobt/nodes/controls/fallback_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import AsyncFallbackNode, FallbackNode

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params

FALLBACK_CASES: dict[str, Case] = {
    "failure-ticks-next-child-in-same-tick-then-resets": (
        '<Fallback name="fb"><Cond name="a"/><Cond name="b"/></Fallback>',
        {"a": "F", "b": "F"},
        [("tick", "FAILURE", "a:tick b:tick", "fb:I a:I b:I")],
    ),
    "running-child-ticked-again-earlier-ones-not": (
        '<Fallback name="fb"><Cond name="a"/><Act name="b"/><Sync name="c"/></Fallback>',
        {"a": "F", "b": "R R F"},
        [
            ("tick", "RUNNING", "a:tick b:start", "fb:R a:F b:R c:I"),
            ("tick", "RUNNING", "b:run", "fb:R a:F b:R c:I"),
            ("tick", "SUCCESS", "b:run c:tick", "fb:I a:I b:I c:I"),
        ],
    ),
    "success-resets-children-and-restarts-at-first": (
        '<Fallback name="fb"><Cond name="a"/><Cond name="b"/><Cond name="c"/></Fallback>',
        {"a": "F", "b": "S F"},
        [
            ("tick", "SUCCESS", "a:tick b:tick", "fb:I a:I b:I c:I"),
            ("tick", "SUCCESS", "a:tick b:tick c:tick", "fb:I a:I b:I c:I"),
        ],
    ),
    "success-after-running-child": (
        '<Fallback name="fb"><Act name="a"/><Cond name="b"/></Fallback>',
        {"a": "R F R", "b": "S"},
        [
            ("tick", "RUNNING", "a:start", "fb:R a:R b:I"),
            ("tick", "SUCCESS", "a:run b:tick", "fb:I a:I b:I"),
            ("tick", "RUNNING", "a:start", "fb:R a:R b:I"),
        ],
    ),
    "all-skipped-gives-skipped": (
        '<Fallback name="fb"><Sync name="a" _skipIf="true"/><Sync name="b" _skipIf="true"/>'
        "</Fallback>",
        {},
        [("tick", "SKIPPED", "", "fb:I a:I b:I")],
    ),
    "skipped-child-passed-over": (
        '<Fallback name="fb"><Sync name="a" _skipIf="true"/><Cond name="b"/></Fallback>',
        {"b": "F"},
        [("tick", "FAILURE", "b:tick", "fb:I a:I b:I")],
    ),
    "skip-count-runs-over-the-ticks-of-one-run": (
        '<Fallback name="fb"><Sync name="a" _skipIf="true"/><Act name="b" _while="w"/></Fallback>',
        {"b": "R"},
        [
            ("set w=true", "", "", "fb:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "fb:R a:I b:R"),
            ("set w=false", "", "", "fb:R a:I b:R"),
            ("tick", "SKIPPED", "b:halt", "fb:I a:I b:I"),
        ],
    ),
    "idle-child-is-a-logic-error": (
        '<Fallback name="fb"><Cond name="a"/><Cond name="b"/></Fallback>',
        {"a": "F", "b": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick b:tick", "")],
    ),
    "halt-halts-running-child-and-restarts-at-first": (
        '<Fallback name="fb"><Cond name="a"/><Act name="b"/></Fallback>',
        {"a": "F", "b": "R"},
        [
            ("tick", "RUNNING", "a:tick b:start", "fb:R a:F b:R"),
            ("halt", "", "b:halt", "fb:I a:I b:I"),
            ("tick", "RUNNING", "a:tick b:start", "fb:R a:F b:R"),
        ],
    ),
}

ASYNC_FALLBACK_CASES: dict[str, Case] = {
    "yields-after-each-synchronous-failure": (
        '<AsyncFallback name="fb"><Cond name="a"/><Cond name="b"/><Cond name="c"/></AsyncFallback>',
        {"a": "F", "b": "F", "c": "F"},
        [
            ("tick", "RUNNING", "a:tick", "fb:R a:F b:I c:I"),
            ("tick", "RUNNING", "b:tick", "fb:R a:F b:F c:I"),
            ("tick", "FAILURE", "c:tick", "fb:I a:I b:I c:I"),
        ],
    ),
    "tick-once-reticks-on-the-wake-up": (
        '<AsyncFallback name="fb"><Cond name="a"/><Cond name="b"/></AsyncFallback>',
        {"a": "F", "b": "F"},
        [("once", "FAILURE", "a:tick b:tick", "fb:I a:I b:I")],
    ),
    "success-does-not-yield": (
        '<AsyncFallback name="fb"><Cond name="a"/><Cond name="b"/></AsyncFallback>',
        {"a": "S"},
        [("tick", "SUCCESS", "a:tick", "fb:I a:I b:I")],
    ),
    "child-that-was-running-does-not-yield": (
        '<AsyncFallback name="fb"><Act name="a"/><Cond name="b"/></AsyncFallback>',
        {"a": "R F", "b": "F"},
        [
            ("tick", "RUNNING", "a:start", "fb:R a:R b:I"),
            ("tick", "FAILURE", "a:run b:tick", "fb:I a:I b:I"),
        ],
    ),
    "skipped-child-does-not-yield": (
        '<AsyncFallback name="fb"><Sync name="a" _skipIf="true"/><Cond name="b"/></AsyncFallback>',
        {"b": "F"},
        [("tick", "FAILURE", "b:tick", "fb:I a:I b:I")],
    ),
    "all-skipped-gives-skipped": (
        '<AsyncFallback name="fb"><Sync name="a" _skipIf="true"/>'
        '<Sync name="b" _skipIf="true"/></AsyncFallback>',
        {},
        [("tick", "SKIPPED", "", "fb:I a:I b:I")],
    ),
    "halt-restarts-at-first": (
        '<AsyncFallback name="fb"><Cond name="a"/><Act name="b"/></AsyncFallback>',
        {"a": "F", "b": "R"},
        [
            ("tick", "RUNNING", "a:tick", "fb:R a:F b:I"),
            ("tick", "RUNNING", "b:start", "fb:R a:F b:R"),
            ("halt", "", "b:halt", "fb:I a:I b:I"),
            ("tick", "RUNNING", "a:tick", "fb:R a:F b:I"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(FALLBACK_CASES))
async def test_fallback(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


@pytest.mark.parametrize(("body", "returns", "rows"), params(ASYNC_FALLBACK_CASES))
async def test_async_fallback(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


def test_registration_ids() -> None:
    factory = aiobt.BehaviorTreeFactory()
    for xml_id, cls in (("Fallback", FallbackNode), ("AsyncFallback", AsyncFallbackNode)):
        registration = factory.registration(xml_id)
        assert registration is not None
        assert registration.node_class is cls
        assert registration.manifest.ports == ()


@pytest.mark.oracle
@pytest.mark.parametrize(
    ("body", "returns", "steps"), oracle_params({**FALLBACK_CASES, **ASYNC_FALLBACK_CASES})
)
async def test_fallback_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
