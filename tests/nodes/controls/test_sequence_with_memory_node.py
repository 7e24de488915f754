"""SequenceWithMemory, tick by tick (aiobt/nodes/controls/sequence_with_memory_node.py)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt.nodes.controls import SequenceWithMemory

from ._helpers import (
    Case,
    Row,
    Script,
    assert_matches_oracle,
    check_rows,
    make_factory,
    oracle_params,
    params,
    wrap,
)

CASES: dict[str, Case] = {
    "yields-after-each-synchronous-success": (
        '<SequenceWithMemory name="swm"><Sync name="a"/><Sync name="b"/></SequenceWithMemory>',
        {},
        [
            ("tick", "RUNNING", "a:tick", "swm:R a:S b:I"),
            ("tick", "SUCCESS", "b:tick", "swm:I a:I b:I"),
            ("tick", "RUNNING", "a:tick", "swm:R a:S b:I"),
        ],
    ),
    "tick-once-reticks-on-the-wake-up": (
        '<SequenceWithMemory name="swm"><Sync name="a"/><Sync name="b"/><Sync name="c"/>'
        "</SequenceWithMemory>",
        {},
        [("once", "SUCCESS", "a:tick b:tick c:tick", "swm:I a:I b:I c:I")],
    ),
    "running-child-ticked-again-no-yield-after-it": (
        '<SequenceWithMemory name="swm"><Act name="a"/><Sync name="b"/></SequenceWithMemory>',
        {"a": "R R S"},
        [
            ("tick", "RUNNING", "a:start", "swm:R a:R b:I"),
            ("tick", "RUNNING", "a:run", "swm:R a:R b:I"),
            ("tick", "SUCCESS", "a:run b:tick", "swm:I a:I b:I"),
        ],
    ),
    "failure-resumes-at-the-failed-child": (
        '<SequenceWithMemory name="swm"><Sync name="a"/><Cond name="c"/><Sync name="b"/>'
        "</SequenceWithMemory>",
        {"c": "F"},
        [
            ("tick", "RUNNING", "a:tick", "swm:R a:S c:I b:I"),
            ("tick", "FAILURE", "c:tick", "swm:I a:S c:I b:I"),
            ("tick", "FAILURE", "c:tick", "swm:I a:S c:I b:I"),
            ("script c=S", "", "", "swm:I a:S c:I b:I"),
            ("tick", "RUNNING", "c:tick", "swm:R a:S c:S b:I"),
            ("tick", "SUCCESS", "b:tick", "swm:I a:I c:I b:I"),
        ],
    ),
    "failure-halts-the-children-from-the-failed-one": (
        '<SequenceWithMemory name="swm"><Sync name="a"/><Act name="b"/></SequenceWithMemory>',
        {"b": "R F"},
        [
            ("tick", "RUNNING", "a:tick", "swm:R a:S b:I"),
            ("tick", "RUNNING", "b:start", "swm:R a:S b:R"),
            ("tick", "FAILURE", "b:run", "swm:I a:S b:I"),
            ("script b=S", "", "", "swm:I a:S b:I"),
            ("tick", "SUCCESS", "b:start", "swm:I a:I b:I"),
        ],
    ),
    "all-skipped-gives-skipped": (
        '<SequenceWithMemory name="swm"><Sync name="a" _skipIf="true"/>'
        '<Sync name="b" _skipIf="true"/></SequenceWithMemory>',
        {},
        [("tick", "SKIPPED", "", "swm:I a:I b:I")],
    ),
    "skipped-child-passed-over-without-yield": (
        '<SequenceWithMemory name="swm"><Sync name="a" _skipIf="true"/><Sync name="b"/>'
        "</SequenceWithMemory>",
        {},
        [("tick", "SUCCESS", "b:tick", "swm:I a:I b:I")],
    ),
    "idle-child-is-a-logic-error": (
        '<SequenceWithMemory name="swm"><Cond name="a"/></SequenceWithMemory>',
        {"a": "I"},
        [("tick", "!you are not allowed to set manually the status to IDLE", "a:tick", "")],
    ),
    "halt-keeps-the-position": (
        '<SequenceWithMemory name="swm"><Sync name="a"/><Act name="b"/><Sync name="c"/>'
        "</SequenceWithMemory>",
        {"b": "R R S"},
        [
            ("tick", "RUNNING", "a:tick", "swm:R a:S b:I c:I"),
            ("tick", "RUNNING", "b:start", "swm:R a:S b:R c:I"),
            ("halt", "", "b:halt", "swm:I a:I b:I c:I"),
            ("tick", "RUNNING", "b:start", "swm:R a:I b:R c:I"),
            ("tick", "SUCCESS", "b:run c:tick", "swm:I a:I b:I c:I"),
            ("tick", "RUNNING", "a:tick", "swm:R a:S b:I c:I"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_sequence_with_memory(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


async def test_position_survives_an_exception() -> None:
    """The child that raised is where the next run resumes, as with BT.CPP's member index."""
    script = Script({"b": "I"})
    tree = make_factory(script).create_tree_from_text(
        wrap(
            '<SequenceWithMemory><Sync name="a"/><Cond name="b"/><Sync name="c"/>'
            "</SequenceWithMemory>"
        )
    )
    async with tree:
        assert await tree.tick_exactly_once() is aiobt.NodeStatus.RUNNING
        with pytest.raises(
            aiobt.NodeExecutionError, match="not allowed to set manually the status to IDLE"
        ):
            await tree.tick_exactly_once()
        script.set("b", "S")
        script.take_log()
        assert await tree.tick_exactly_once() is aiobt.NodeStatus.RUNNING
        assert await tree.tick_exactly_once() is aiobt.NodeStatus.SUCCESS
        assert script.take_log() == "b:tick c:tick"


def test_registration_id() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("SequenceWithMemory")
    assert registration is not None
    assert registration.node_class is SequenceWithMemory


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_sequence_with_memory_matches_oracle(
    body: str, returns: dict[str, str], steps: list[str]
) -> None:
    await assert_matches_oracle(body, returns, steps)
