"""The recorder behind every observer: one timestamp per tick for batch loggers, one per change
outside ticks and for callbacks, hand-overs at tick ends, nothing left on the tree after the
last observer leaves. On virtual time, so that times are exact."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import anyio
import pytest

import aiobt
from aiobt import BatchLogger, NodeStatus, StatusChangeLogger
from aiobt.observers import _recorder
from aiobt.observers.batch import Transition
from aiobt.testing import VirtualClock, wrap_main
from aiobt.testing.pytest_plugin import virtual_anyio_backend

pytestmark = pytest.mark.anyio
anyio_backend = virtual_anyio_backend()


class Timed(BatchLogger):
    """``(seconds since the first change, "name prev->status")``, and the hand-overs."""

    def __init__(self, tree: aiobt.Tree) -> None:
        self.changes: list[tuple[float, str]] = []
        self.calls = 0
        self._origin: float | None = None
        super().__init__(tree)

    def consume(self, transitions: Sequence[Transition]) -> None:
        self.calls += 1
        for timestamp, node, prev, status in transitions:
            if self._origin is None:
                self._origin = timestamp
            line = f"{node.name} {prev.name}->{status.name}"
            self.changes.append((round(timestamp - self._origin, 6), line))


def _tree(body: str) -> aiobt.Tree:
    return aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main(body))


SLOW = '<Sequence><AlwaysSuccess name="a"/><Sleep name="s" msec="5000"/></Sequence>'


async def test_a_tick_has_one_time_and_a_halt_its_own(virtual_clock: VirtualClock) -> None:
    tree = _tree(SLOW)
    timed = Timed(tree)
    async with tree:
        assert await tree.tick_once() is NodeStatus.RUNNING
        await anyio.sleep(2)
        await tree.halt_tree()
    timed.close()
    assert timed.changes == [
        (0.0, "Sequence IDLE->RUNNING"),
        (0.0, "a IDLE->SUCCESS"),
        (0.0, "s IDLE->RUNNING"),
        (2.0, "a SUCCESS->IDLE"),
        (2.0, "s RUNNING->IDLE"),
        (2.0, "Sequence RUNNING->IDLE"),
    ]


async def test_callbacks_and_batch_loggers_together(virtual_clock: VirtualClock) -> None:
    """A per-change callback makes every change go through Python; the batch loggers get
    the same changes, in the same order."""
    seen: list[tuple[float, str]] = []

    class Lines(StatusChangeLogger):
        def callback(
            self, timestamp: float, node: aiobt.TreeNode, prev: NodeStatus, status: NodeStatus
        ) -> None:
            seen.append((timestamp, f"{node.name} {prev.name}->{status.name}"))

    tree = _tree(SLOW)
    timed = Timed(tree)
    lines = Lines(tree)
    async with tree:
        await tree.tick_once()
        await anyio.sleep(1)
        await tree.halt_tree()
    lines.close()
    timed.close()
    assert [line for _, line in timed.changes] == [line for _, line in seen]
    assert [t for t, _ in timed.changes] == [round(t - seen[0][0], 6) for t, _ in seen]


async def test_a_full_buffer_is_handed_over_at_the_end_of_a_tick(
    virtual_clock: VirtualClock, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Virtual time stands still, so only the buffer's size hands changes over during the
    run: at the end of the first tick (the interval), then at the end of each tick that
    leaves BATCH_SIZE changes waiting; never in the middle of a tick."""
    monkeypatch.setattr(_recorder, "BATCH_SIZE", 1024)
    leaves = 1024 // 8
    tree = _tree("<Sequence>" + "<AlwaysSuccess/>" * leaves + "</Sequence>")
    timed = Timed(tree)
    sizes: list[int] = []
    async with tree:
        for _ in range(12):
            await tree.tick_exactly_once()
            sizes.append(len(timed.changes))
    per_tick = 2 * leaves + 3  # the Sequence: 3, one of them (its reset) after the tick
    assert timed.calls >= 3
    handed = sorted(set(sizes))
    assert handed[0] == per_tick - 1  # the first tick, without the root's reset after it
    for before, after in itertools.pairwise(handed[1:]):
        assert 1024 <= after - before < 1024 + per_tick
    assert timed.changes[per_tick - 2][1] == "Sequence RUNNING->SUCCESS"
    timed.close()
    assert len(timed.changes) == 12 * per_tick


async def test_nothing_is_left_on_the_tree_after_the_last_observer() -> None:
    tree = _tree(SLOW)
    nodes = list(tree.iter_nodes())
    observer = aiobt.TreeObserver(tree)
    changes = tree.changes()
    assert "execute_tick" in vars(tree.root_node)  # the tick's timestamp is taken there
    assert all(node._trace is not None for node in nodes)
    observer.close()
    assert all(node._trace is not None for node in nodes)  # the stream still observes
    changes.close()
    assert "execute_tick" not in vars(tree.root_node)
    assert all(node._trace is None for node in nodes)
    assert tree._context.observers == []


async def test_ticks_without_changes_keep_nothing(virtual_clock: VirtualClock) -> None:
    """A RUNNING tree ticked again and again (no change) does not grow the recorder."""
    tree = _tree('<Sleep msec="5000"/>')
    timed = Timed(tree)
    async with tree:
        for _ in range(1000):
            await tree.tick_exactly_once()
        assert len(timed._recorder.times) == 1
        timed.flush()
        assert timed.changes == [(0.0, "Sleep IDLE->RUNNING")]
    timed.close()
