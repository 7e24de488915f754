"""A node that returns SKIPPED is notified IDLE -> SKIPPED -> IDLE (BT.CPP notifies nothing:
docs/differences.md); SKIPPED is still never stored as a node's status."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import TransitionRecorder, wrap_main

pytestmark = pytest.mark.anyio


async def _record(body: str, ticks: int = 1, **entries: int) -> list[list[str]]:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main(body))
    for key, value in entries.items():
        tree.root_blackboard().set(key, value)
    recorder = TransitionRecorder(tree, skipped=True)
    async with tree:
        for _ in range(ticks):
            await tree.tick_once()
            assert all(node.status is not NodeStatus.SKIPPED for node in tree.iter_nodes())
    return recorder.ticks


async def test_skip_if_on_a_leaf() -> None:
    assert await _record(
        '<Sequence><AlwaysSuccess _skipIf="true"/><AlwaysFailure/></Sequence>'
    ) == [
        [
            "Sequence IDLE->RUNNING",
            "AlwaysSuccess IDLE->SKIPPED",
            "AlwaysSuccess SKIPPED->IDLE",
            "AlwaysFailure IDLE->FAILURE",
            "AlwaysFailure FAILURE->IDLE",
            "Sequence RUNNING->FAILURE",
            "Sequence FAILURE->IDLE",
        ]
    ]


async def test_while_false_before_the_start() -> None:
    assert await _record('<AlwaysSuccess _while="false"/>') == [
        ["AlwaysSuccess IDLE->SKIPPED", "AlwaysSuccess SKIPPED->IDLE"]
    ]


async def test_while_turning_false_halts_then_skips() -> None:
    body = (
        '<ReactiveSequence><Script code="n:=n+1"/><KeepRunningUntilFailure _while="n &lt; 2">'
        "<AlwaysSuccess/></KeepRunningUntilFailure></ReactiveSequence>"
    )
    ticks = await _record(body, ticks=2, n=0)
    assert ticks[1] == [
        "Script IDLE->SUCCESS",
        "KeepRunningUntilFailure RUNNING->IDLE",
        "KeepRunningUntilFailure IDLE->SKIPPED",
        "KeepRunningUntilFailure SKIPPED->IDLE",
        "Script SUCCESS->IDLE",
        "ReactiveSequence RUNNING->SUCCESS",
        "ReactiveSequence SUCCESS->IDLE",
    ]


async def test_a_control_whose_children_all_skipped() -> None:
    """Its tick() returns SKIPPED: it goes back to IDLE, then is notified as skipped."""
    assert await _record('<Sequence><AlwaysSuccess _skipIf="true"/></Sequence>') == [
        [
            "Sequence IDLE->RUNNING",
            "AlwaysSuccess IDLE->SKIPPED",
            "AlwaysSuccess SKIPPED->IDLE",
            "Sequence RUNNING->IDLE",
            "Sequence IDLE->SKIPPED",
            "Sequence SKIPPED->IDLE",
        ]
    ]


async def test_recorder_hides_skipped_by_default() -> None:
    """The conformance format is BT.CPP's: no SKIPPED lines unless asked."""
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<AlwaysSuccess _skipIf="true"/>')
    )
    recorder = TransitionRecorder(tree)
    assert await tree.tick_while_running() is NodeStatus.SKIPPED
    assert recorder.ticks == [[]]
