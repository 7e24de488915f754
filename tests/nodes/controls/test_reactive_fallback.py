"""ReactiveFallback, tick by tick (aiobt/nodes/controls/reactive_fallback.py)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

import aiobt
from aiobt.nodes.controls import ReactiveFallback, ReactiveSequence

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params

CASES: dict[str, Case] = {
    "failure-ticks-every-child-then-resets": (
        '<ReactiveFallback name="rf"><Cond name="a"/><Cond name="b"/></ReactiveFallback>',
        {"a": "F", "b": "F"},
        [("tick", "FAILURE", "a:tick b:tick", "rf:I a:I b:I")],
    ),
    "earlier-children-reticked-every-tick": (
        '<ReactiveFallback name="rf"><Cond name="c"/><Act name="a"/><Sync name="b"/>'
        "</ReactiveFallback>",
        {"c": "F", "a": "R R S"},
        [
            ("tick", "RUNNING", "c:tick a:start", "rf:R c:I a:R b:I"),
            ("tick", "RUNNING", "c:tick a:run", "rf:R c:I a:R b:I"),
            ("tick", "SUCCESS", "c:tick a:run", "rf:I c:I a:I b:I"),
        ],
    ),
    "success-halts-the-running-child": (
        '<ReactiveFallback name="rf"><Cond name="c"/><Act name="a"/></ReactiveFallback>',
        {"c": "F S", "a": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "rf:R c:I a:R"),
            ("tick", "SUCCESS", "c:tick a:halt", "rf:I c:I a:I"),
        ],
    ),
    "running-earlier-child-halts-later-running-one": (
        '<ReactiveFallback name="rf"><Act name="a1"/><Act name="a2"/></ReactiveFallback>',
        {"a1": "F R", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rf:R a1:I a2:R"),
            ("tick", "RUNNING", "a1:start a2:halt", "rf:R a1:R a2:I"),
        ],
    ),
    "first-async-child-succeeding-ends-it": (
        '<ReactiveFallback name="rf"><Act name="a1"/><Act name="a2"/></ReactiveFallback>',
        {"a1": "R S"},
        [
            ("tick", "RUNNING", "a1:start", "rf:R a1:R a2:I"),
            ("tick", "SUCCESS", "a1:run", "rf:I a1:I a2:I"),
        ],
    ),
    "skipped-child-is-evaluated-again-next-tick": (
        '<ReactiveFallback name="rf"><Cond name="a" _skipIf="sk"/><Act name="b"/>'
        "</ReactiveFallback>",
        {"a": "F", "b": "R"},
        [
            ("set sk=true", "", "", "rf:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "rf:R a:I b:R"),
            ("set sk=false", "", "", "rf:R a:I b:R"),
            ("tick", "RUNNING", "a:tick b:run", "rf:R a:I b:R"),
        ],
    ),
    "all-skipped-gives-skipped": (
        '<ReactiveFallback name="rf"><Sync name="a" _skipIf="true"/>'
        '<Sync name="b" _skipIf="true"/></ReactiveFallback>',
        {},
        [("tick", "SKIPPED", "", "rf:I a:I b:I")],
    ),
    "skipped-counts-only-in-this-tick": (
        '<ReactiveFallback name="rf"><Sync name="a" _skipIf="true"/><Act name="b" _while="w"/>'
        "</ReactiveFallback>",
        {"b": "R"},
        [
            ("set w=true", "", "", "rf:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "rf:R a:I b:R"),
            ("set w=false", "", "", "rf:R a:I b:R"),
            ("tick", "SKIPPED", "b:halt", "rf:I a:I b:I"),
        ],
    ),
    "one-skipped-one-failure-gives-failure": (
        '<ReactiveFallback name="rf"><Sync name="a" _skipIf="true"/><Cond name="b"/>'
        "</ReactiveFallback>",
        {"b": "F"},
        [("tick", "FAILURE", "b:tick", "rf:I a:I b:I")],
    ),
    "idle-child-is-a-logic-error": (
        '<ReactiveFallback name="rf"><Cond name="a"/><Cond name="b"/></ReactiveFallback>',
        {"a": "F", "b": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick b:tick", "")],
    ),
    "halt-halts-running-child-and-resets": (
        '<ReactiveFallback name="rf"><Cond name="c"/><Act name="a"/></ReactiveFallback>',
        {"c": "F", "a": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "rf:R c:I a:R"),
            ("halt", "", "a:halt", "rf:I c:I a:I"),
            ("tick", "RUNNING", "c:tick a:start", "rf:R c:I a:R"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_reactive_fallback(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


@pytest.fixture
def exception_enabled() -> Iterator[None]:
    ReactiveFallback.enable_exception(True)
    try:
        yield
    finally:
        ReactiveFallback.enable_exception(False)


@pytest.mark.usefixtures("exception_enabled")
async def test_enable_exception_refuses_a_second_running_child() -> None:
    """With the exception enabled, a RUNNING child other than the first one raises (and the
    error halts the tree, hence ``a1:halt``)."""
    await check_rows(
        '<ReactiveFallback name="rf"><Act name="a1"/><Act name="a2"/></ReactiveFallback>',
        {"a1": "F R", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rf:R a1:I a2:R"),
            ("tick", "!only a single child can return RUNNING", "a1:start a2:halt a1:halt", ""),
        ],
    )


@pytest.mark.usefixtures("exception_enabled")
async def test_halt_forgets_the_running_child() -> None:
    await check_rows(
        '<ReactiveFallback name="rf"><Act name="a1"/><Act name="a2"/></ReactiveFallback>',
        {"a1": "F R", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rf:R a1:I a2:R"),
            ("halt", "", "a2:halt", "rf:I a1:I a2:I"),
            ("tick", "RUNNING", "a1:start", "rf:R a1:R a2:I"),
        ],
    )


def _flags() -> tuple[bool, bool]:
    return ReactiveFallback.throw_if_multiple_running, ReactiveSequence.throw_if_multiple_running


def test_enable_exception_is_per_class() -> None:
    assert _flags() == (False, False)
    ReactiveFallback.enable_exception(True)
    try:
        assert _flags() == (True, False)
    finally:
        ReactiveFallback.enable_exception(False)
    assert _flags() == (False, False)


def test_registration_id() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("ReactiveFallback")
    assert registration is not None
    assert registration.node_class is ReactiveFallback


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_reactive_fallback_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
