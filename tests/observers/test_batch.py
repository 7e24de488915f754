"""BatchLogger: the transitions of a tree in order, in batches, each logger its lifetime's."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

import aiobt
from aiobt import BatchLogger, NodeStatus, StatusChangeLogger
from aiobt.observers.batch import Transition
from aiobt.testing import wrap_main

pytestmark = pytest.mark.anyio


class Recorder(BatchLogger):
    def __init__(self, tree: aiobt.Tree, **options: bool) -> None:
        self.lines: list[str] = []
        self.calls = 0
        self.live: list[bool] = []
        super().__init__(tree, **options)

    def consume(self, transitions: Sequence[Transition]) -> None:
        self.calls += 1
        for _, node, prev, status in transitions:
            self.lines.append(f"{node.name} {prev.name}->{status.name}")
            self.live.append(node.status is status or status is NodeStatus.SKIPPED)


def _tree(body: str) -> aiobt.Tree:
    return aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main(body))


SKIP = '<Sequence><AlwaysFailure name="x" _skipIf="true"/><AlwaysSuccess name="y"/></Sequence>'
SKIP_LINES = [
    "Sequence IDLE->RUNNING",
    "x IDLE->SKIPPED",
    "x SKIPPED->IDLE",
    "y IDLE->SUCCESS",
    "y SUCCESS->IDLE",
    "Sequence RUNNING->SUCCESS",
    "Sequence SUCCESS->IDLE",
]


async def test_transitions_arrive_in_order_with_skipped() -> None:
    tree = _tree(SKIP)
    recorder = Recorder(tree)
    await tree.tick_while_running()
    recorder.flush()
    assert recorder.lines == SKIP_LINES
    recorder.close()
    assert tree._context.observers == []


async def test_transition_to_idle_can_be_dropped() -> None:
    tree = _tree(SKIP)
    recorder = Recorder(tree)
    recorder.transition_to_idle = False
    await tree.tick_while_running()
    recorder.close()
    assert recorder.lines == [line for line in SKIP_LINES if not line.endswith("->IDLE")]


async def test_unbatched_logger_sees_each_change_when_it_happens() -> None:
    tree = _tree(SKIP)
    recorder = Recorder(tree, batched=False)
    await tree.tick_while_running()
    assert recorder.lines == SKIP_LINES
    assert recorder.calls == len(SKIP_LINES)
    assert all(recorder.live)


class Failing(BatchLogger):
    def consume(self, transitions: Sequence[Transition]) -> None:
        raise OSError("disk full")


async def test_a_failing_logger_does_not_break_the_tick() -> None:
    tree = _tree(SKIP)
    failing = Failing(tree)
    other = Recorder(tree)
    assert await tree.tick_while_running() is NodeStatus.SUCCESS
    with pytest.raises(OSError, match="disk full"):
        failing.flush()
    failing.close()  # the error was reported once
    other.close()
    assert other.lines == SKIP_LINES


async def test_status_change_logger_hides_skipped_unless_asked() -> None:
    """BT.CPP's StatusChangeLogger never sees SKIPPED; show_skipped opts in."""

    class Lines(StatusChangeLogger):
        def __init__(self, tree: aiobt.Tree) -> None:
            super().__init__(tree)
            self.lines: list[str] = []

        def callback(
            self, timestamp: float, node: aiobt.TreeNode, prev: NodeStatus, status: NodeStatus
        ) -> None:
            self.lines.append(f"{node.name} {prev.name}->{status.name}")

    tree = _tree(SKIP)
    hidden, shown = Lines(tree), Lines(tree)
    shown.show_skipped = True
    await tree.tick_while_running()
    assert shown.lines == SKIP_LINES
    assert hidden.lines == [line for line in SKIP_LINES if "SKIPPED" not in line]
