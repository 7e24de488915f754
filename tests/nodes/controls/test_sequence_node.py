"""Sequence and AsyncSequence, tick by tick (aiobt/nodes/controls/sequence_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import AsyncSequenceNode, SequenceNode
from aiobt.nodes.leaf import SyncActionNode
from aiobt.nodes.tree_node import NodeConfig

from ._helpers import Case, Row, assert_matches_oracle, check_rows, oracle_params, params

SEQUENCE_CASES: dict[str, Case] = {
    "success-ticks-next-child-in-same-tick-then-resets": (
        '<Sequence name="seq"><Sync name="a"/><Sync name="b"/></Sequence>',
        {},
        [("tick", "SUCCESS", "a:tick b:tick", "seq:I a:I b:I")],
    ),
    "running-child-ticked-again-earlier-ones-not": (
        '<Sequence name="seq"><Sync name="a"/><Act name="b"/><Sync name="c"/></Sequence>',
        {"b": "R R S"},
        [
            ("tick", "RUNNING", "a:tick b:start", "seq:R a:S b:R c:I"),
            ("tick", "RUNNING", "b:run", "seq:R a:S b:R c:I"),
            ("tick", "SUCCESS", "b:run c:tick", "seq:I a:I b:I c:I"),
        ],
    ),
    "failure-resets-children-and-restarts-at-first": (
        '<Sequence name="seq"><Sync name="a"/><Sync name="b"/><Sync name="c"/></Sequence>',
        {"b": "F S"},
        [
            ("tick", "FAILURE", "a:tick b:tick", "seq:I a:I b:I c:I"),
            ("tick", "SUCCESS", "a:tick b:tick c:tick", "seq:I a:I b:I c:I"),
        ],
    ),
    "failure-after-running-child": (
        '<Sequence name="seq"><Act name="a"/><Cond name="b"/></Sequence>',
        {"a": "R S R", "b": "F"},
        [
            ("tick", "RUNNING", "a:start", "seq:R a:R b:I"),
            ("tick", "FAILURE", "a:run b:tick", "seq:I a:I b:I"),
            ("tick", "RUNNING", "a:start", "seq:R a:R b:I"),
        ],
    ),
    "all-skipped-gives-skipped": (
        '<Sequence name="seq"><Sync name="a" _skipIf="true"/>'
        '<Sync name="b" _skipIf="true"/></Sequence>',
        {},
        [("tick", "SKIPPED", "", "seq:I a:I b:I")],
    ),
    "skipped-child-passed-over": (
        '<Sequence name="seq"><Sync name="a" _skipIf="true"/><Cond name="b"/></Sequence>',
        {"b": "F"},
        [("tick", "FAILURE", "b:tick", "seq:I a:I b:I")],
    ),
    "skipped-then-running-is-not-skipped": (
        '<Sequence name="seq"><Sync name="a" _skipIf="true"/><Act name="b"/></Sequence>',
        {"b": "R S"},
        [
            ("tick", "RUNNING", "b:start", "seq:R a:I b:R"),
            ("tick", "SUCCESS", "b:run", "seq:I a:I b:I"),
        ],
    ),
    "skip-count-runs-over-the-ticks-of-one-run": (
        '<Sequence name="seq"><Sync name="a" _skipIf="true"/><Act name="b" _while="w"/></Sequence>',
        {"b": "R"},
        [
            ("set w=true", "", "", "seq:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "seq:R a:I b:R"),
            ("set w=false", "", "", "seq:R a:I b:R"),
            ("tick", "SKIPPED", "b:halt", "seq:I a:I b:I"),
        ],
    ),
    "idle-child-is-a-logic-error": (
        '<Sequence name="seq"><Sync name="a"/><Cond name="b"/></Sequence>',
        {"b": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick b:tick", "")],
    ),
    "halt-halts-running-child-and-restarts-at-first": (
        '<Sequence name="seq"><Sync name="a"/><Act name="b"/></Sequence>',
        {"b": "R"},
        [
            ("tick", "RUNNING", "a:tick b:start", "seq:R a:S b:R"),
            ("halt", "", "b:halt", "seq:I a:I b:I"),
            ("tick", "RUNNING", "a:tick b:start", "seq:R a:S b:R"),
        ],
    ),
    "halt-zeroes-the-skip-count": (
        '<Sequence name="seq"><Sync name="a" _skipIf="true"/><Act name="b" _skipIf="sk"/>'
        "</Sequence>",
        {"b": "R"},
        [
            ("set sk=false", "", "", "seq:I a:I b:I"),
            ("tick", "RUNNING", "b:start", "seq:R a:I b:R"),
            ("halt", "", "b:halt", "seq:I a:I b:I"),
            ("set sk=true", "", "", "seq:I a:I b:I"),
            ("tick", "SKIPPED", "", "seq:I a:I b:I"),
        ],
    ),
}

ASYNC_SEQUENCE_CASES: dict[str, Case] = {
    "yields-after-each-synchronous-success": (
        '<AsyncSequence name="seq"><Sync name="a"/><Sync name="b"/><Sync name="c"/>'
        "</AsyncSequence>",
        {},
        [
            ("tick", "RUNNING", "a:tick", "seq:R a:S b:I c:I"),
            ("tick", "RUNNING", "b:tick", "seq:R a:S b:S c:I"),
            ("tick", "SUCCESS", "c:tick", "seq:I a:I b:I c:I"),
        ],
    ),
    "tick-once-reticks-on-the-wake-up": (
        '<AsyncSequence name="seq"><Sync name="a"/><Sync name="b"/><Sync name="c"/>'
        "</AsyncSequence>",
        {},
        [("once", "SUCCESS", "a:tick b:tick c:tick", "seq:I a:I b:I c:I")],
    ),
    "child-that-was-running-does-not-yield": (
        '<AsyncSequence name="seq"><Act name="a"/><Sync name="b"/></AsyncSequence>',
        {"a": "R S"},
        [
            ("tick", "RUNNING", "a:start", "seq:R a:R b:I"),
            ("tick", "SUCCESS", "a:run b:tick", "seq:I a:I b:I"),
        ],
    ),
    "skipped-child-does-not-yield": (
        '<AsyncSequence name="seq"><Sync name="a" _skipIf="true"/><Sync name="b"/></AsyncSequence>',
        {},
        [("tick", "SUCCESS", "b:tick", "seq:I a:I b:I")],
    ),
    "failure-resets-and-restarts": (
        '<AsyncSequence name="seq"><Sync name="a"/><Cond name="b"/><Sync name="c"/>'
        "</AsyncSequence>",
        {"b": "F"},
        [
            ("tick", "RUNNING", "a:tick", "seq:R a:S b:I c:I"),
            ("tick", "FAILURE", "b:tick", "seq:I a:I b:I c:I"),
            ("tick", "RUNNING", "a:tick", "seq:R a:S b:I c:I"),
        ],
    ),
    "all-skipped-gives-skipped": (
        '<AsyncSequence name="seq"><Sync name="a" _skipIf="true"/>'
        '<Sync name="b" _skipIf="true"/></AsyncSequence>',
        {},
        [("tick", "SKIPPED", "", "seq:I a:I b:I")],
    ),
    "halt-restarts-at-first": (
        '<AsyncSequence name="seq"><Sync name="a"/><Act name="b"/></AsyncSequence>',
        {"b": "R"},
        [
            ("tick", "RUNNING", "a:tick", "seq:R a:S b:I"),
            ("tick", "RUNNING", "b:start", "seq:R a:S b:R"),
            ("halt", "", "b:halt", "seq:I a:I b:I"),
            ("tick", "RUNNING", "a:tick", "seq:R a:S b:I"),
        ],
    ),
    "reactive-parent-interrupts-between-children": (
        '<ReactiveSequence name="rs"><Cond name="c"/>'
        '<AsyncSequence name="seq"><Sync name="a"/><Sync name="b"/></AsyncSequence>'
        "</ReactiveSequence>",
        {"c": "S F"},
        [
            ("tick", "RUNNING", "c:tick a:tick", "rs:R c:I seq:R a:S b:I"),
            ("tick", "FAILURE", "c:tick", "rs:I c:I seq:I a:I b:I"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(SEQUENCE_CASES))
async def test_sequence(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


@pytest.mark.parametrize(("body", "returns", "rows"), params(ASYNC_SEQUENCE_CASES))
async def test_async_sequence(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


class _Ok(SyncActionNode):
    def tick(self) -> aiobt.NodeStatus:
        return aiobt.NodeStatus.SUCCESS


def test_async_sequence_outside_a_tree_does_not_yield() -> None:
    """Without a tree there is no wake-up signal, so AsyncSequence runs straight through
    (BT.CPP's ``requiresWakeUp()``)."""
    bb = aiobt.Blackboard.create()
    node = AsyncSequenceNode("seq", NodeConfig(bb))
    node.add_child(_Ok("a", NodeConfig(bb)))
    node.add_child(_Ok("b", NodeConfig(bb)))
    assert node.execute_tick() is aiobt.NodeStatus.SUCCESS


def test_registration_ids() -> None:
    factory = aiobt.BehaviorTreeFactory()
    for xml_id, cls in (("Sequence", SequenceNode), ("AsyncSequence", AsyncSequenceNode)):
        registration = factory.registration(xml_id)
        assert registration is not None
        assert registration.node_class is cls
        assert registration.manifest.ports == ()


@pytest.mark.oracle
@pytest.mark.parametrize(
    ("body", "returns", "steps"), oracle_params({**SEQUENCE_CASES, **ASYNC_SEQUENCE_CASES})
)
async def test_sequence_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
