"""ReactiveSequence, tick by tick (aiobt/nodes/controls/reactive_sequence.py)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

import aiobt
from aiobt.nodes.controls import ReactiveFallback, ReactiveSequence

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params

CASES: dict[str, Case] = {
    "success-ticks-every-child-then-resets": (
        '<ReactiveSequence name="rs"><Sync name="a"/><Sync name="b"/></ReactiveSequence>',
        {},
        [("tick", "SUCCESS", "a:tick b:tick", "rs:I a:I b:I")],
    ),
    "earlier-children-reticked-every-tick": (
        '<ReactiveSequence name="rs"><Sync name="c"/><Act name="a"/><Sync name="b"/>'
        "</ReactiveSequence>",
        {"a": "R R S"},
        [
            ("tick", "RUNNING", "c:tick a:start", "rs:R c:I a:R b:I"),
            ("tick", "RUNNING", "c:tick a:run", "rs:R c:I a:R b:I"),
            ("tick", "SUCCESS", "c:tick a:run b:tick", "rs:I c:I a:I b:I"),
        ],
    ),
    "failure-halts-the-running-child": (
        '<ReactiveSequence name="rs"><Cond name="c"/><Act name="a"/></ReactiveSequence>',
        {"c": "S F", "a": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "rs:R c:I a:R"),
            ("tick", "FAILURE", "c:tick a:halt", "rs:I c:I a:I"),
        ],
    ),
    "running-earlier-child-halts-later-running-one": (
        '<ReactiveSequence name="rs"><Act name="a1"/><Act name="a2"/></ReactiveSequence>',
        {"a1": "S R", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rs:R a1:I a2:R"),
            ("tick", "RUNNING", "a1:start a2:halt", "rs:R a1:R a2:I"),
        ],
    ),
    "two-async-children-take-turns-without-end": (
        '<ReactiveSequence name="rs"><Act name="a1"/><Act name="a2"/></ReactiveSequence>',
        {"a1": "R S R S R S", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start", "rs:R a1:R a2:I"),
            ("tick", "RUNNING", "a1:run a2:start", "rs:R a1:I a2:R"),
            ("tick", "RUNNING", "a1:start a2:halt", "rs:R a1:R a2:I"),
            ("tick", "RUNNING", "a1:run a2:start", "rs:R a1:I a2:R"),
            ("tick", "RUNNING", "a1:start a2:halt", "rs:R a1:R a2:I"),
        ],
    ),
    "skipped-child-is-evaluated-again-next-tick": (
        '<ReactiveSequence name="rs"><Sync name="a" _skipIf="sk"/><Act name="b"/>'
        "</ReactiveSequence>",
        {"b": "R"},
        [
            ("set sk=true", "", "", "rs:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "rs:R a:I b:R"),
            ("set sk=false", "", "", "rs:R a:I b:R"),
            ("tick", "RUNNING", "a:tick b:run", "rs:R a:I b:R"),
        ],
    ),
    "all-skipped-gives-skipped": (
        '<ReactiveSequence name="rs"><Sync name="a" _skipIf="true"/>'
        '<Sync name="b" _skipIf="true"/></ReactiveSequence>',
        {},
        [("tick", "SKIPPED", "", "rs:I a:I b:I")],
    ),
    "skipped-counts-only-in-this-tick": (
        '<ReactiveSequence name="rs"><Sync name="a" _skipIf="true"/><Act name="b" _while="w"/>'
        "</ReactiveSequence>",
        {"b": "R"},
        [
            ("set w=true", "", "", "rs:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "rs:R a:I b:R"),
            ("set w=false", "", "", "rs:R a:I b:R"),
            ("tick", "SKIPPED", "b:halt", "rs:I a:I b:I"),
        ],
    ),
    "one-skipped-one-success-gives-success": (
        '<ReactiveSequence name="rs"><Sync name="a" _skipIf="true"/><Sync name="b"/>'
        "</ReactiveSequence>",
        {},
        [("tick", "SUCCESS", "b:tick", "rs:I a:I b:I")],
    ),
    "idle-child-is-a-logic-error": (
        '<ReactiveSequence name="rs"><Sync name="a"/><Cond name="b"/></ReactiveSequence>',
        {"b": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick b:tick", "")],
    ),
    "halt-halts-running-child-and-resets": (
        '<ReactiveSequence name="rs"><Cond name="c"/><Act name="a"/></ReactiveSequence>',
        {"a": "R"},
        [
            ("tick", "RUNNING", "c:tick a:start", "rs:R c:I a:R"),
            ("halt", "", "a:halt", "rs:I c:I a:I"),
            ("tick", "RUNNING", "c:tick a:start", "rs:R c:I a:R"),
        ],
    ),
    "inner-async-sequence-is-interrupted": (
        '<ReactiveSequence name="rs"><Cond name="c"/>'
        '<AsyncSequence name="seq"><Sync name="a"/><Sync name="b"/></AsyncSequence>'
        "</ReactiveSequence>",
        {"c": "S S F"},
        [
            ("tick", "RUNNING", "c:tick a:tick", "rs:R c:I seq:R a:S b:I"),
            ("tick", "SUCCESS", "c:tick b:tick", "rs:I c:I seq:I a:I b:I"),
            ("tick", "FAILURE", "c:tick", "rs:I c:I seq:I a:I b:I"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_reactive_sequence(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


@pytest.fixture
def exception_enabled() -> Iterator[None]:
    ReactiveSequence.enable_exception(True)
    try:
        yield
    finally:
        ReactiveSequence.enable_exception(False)


@pytest.mark.usefixtures("exception_enabled")
async def test_enable_exception_refuses_a_second_running_child() -> None:
    """With the exception enabled, a RUNNING child other than the first one raises (and the
    error halts the tree, hence ``a1:halt``)."""
    await check_rows(
        '<ReactiveSequence name="rs"><Act name="a1"/><Act name="a2"/></ReactiveSequence>',
        {"a1": "S R", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rs:R a1:I a2:R"),
            ("tick", "!only a single child can return RUNNING", "a1:start a2:halt a1:halt", ""),
        ],
    )


@pytest.mark.usefixtures("exception_enabled")
async def test_halt_forgets_the_running_child() -> None:
    await check_rows(
        '<ReactiveSequence name="rs"><Act name="a1"/><Act name="a2"/></ReactiveSequence>',
        {"a1": "S R", "a2": "R"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rs:R a1:I a2:R"),
            ("halt", "", "a2:halt", "rs:I a1:I a2:I"),
            ("tick", "RUNNING", "a1:start", "rs:R a1:R a2:I"),
        ],
    )


@pytest.mark.usefixtures("exception_enabled")
async def test_completion_forgets_the_running_child() -> None:
    await check_rows(
        '<ReactiveSequence name="rs"><Act name="a1"/><Act name="a2"/></ReactiveSequence>',
        {"a1": "S S R", "a2": "R S"},
        [
            ("tick", "RUNNING", "a1:start a2:start", "rs:R a1:I a2:R"),
            ("tick", "SUCCESS", "a1:start a2:run", "rs:I a1:I a2:I"),
            ("tick", "RUNNING", "a1:start", "rs:R a1:R a2:I"),
        ],
    )


def _flags() -> tuple[bool, bool]:
    return ReactiveSequence.throw_if_multiple_running, ReactiveFallback.throw_if_multiple_running


def test_enable_exception_is_per_class() -> None:
    assert _flags() == (False, False)
    ReactiveSequence.enable_exception(True)
    try:
        assert _flags() == (True, False)
    finally:
        ReactiveSequence.enable_exception(False)
    assert _flags() == (False, False)


def test_registration_id() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("ReactiveSequence")
    assert registration is not None
    assert registration.node_class is ReactiveSequence


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_reactive_sequence_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
