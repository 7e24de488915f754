"""Each logger's batch path (``_consume_batch``: patterns, joins) against its transition path
(``consume``: one transition at a time), attached to the same random runs: the same files,
rows and statistics. And the batches against a per-change callback: the same changes.

The runs are random trees of built-in nodes (controls, decorators, async Sleeps, scripts,
``_skipIf``), ticked on virtual time with halts and errors in between."""

from __future__ import annotations

import contextlib
import json
import random
import sqlite3
from contextlib import ExitStack, suppress
from pathlib import Path
from typing import Any

import anyio
import pytest

import aiobt
from aiobt import BatchLogger, NodeStatus, StatusChangeLogger, TreeObserver
from aiobt.loggers import ChromeTraceLogger, FileLogger2, JsonLinesLogger, SqliteLogger, read_btlog
from aiobt.observers import _segments, tree_observer
from aiobt.testing import wrap_main
from aiobt.testing.pytest_plugin import virtual_anyio_backend

pytestmark = pytest.mark.anyio
anyio_backend = virtual_anyio_backend()

_LEAVES = (
    "<AlwaysSuccess/>",
    "<AlwaysFailure/>",
    '<Sleep msec="{ms}"/>',
    '<Script code="n := n + 1"/>',
    '<ScriptCondition code="n &lt; 4 || n &gt; 9"/>',
    '<AlwaysSuccess _skipIf="n == 2 || n == 7"/>',
    '<Sleep msec="{ms}" _skipIf="n &gt; 5 &amp;&amp; n &lt; 12"/>',
    "<Work/>",
)
_CONTROLS = (
    "Sequence",
    "Fallback",
    "SequenceWithMemory",
    "ReactiveSequence",
    "ReactiveFallback",
    "Parallel",
)
_DECORATORS = (
    "<Inverter>{}</Inverter>",
    "<ForceSuccess>{}</ForceSuccess>",
    "<ForceFailure>{}</ForceFailure>",
    '<RetryUntilSuccessful num_attempts="2">{}</RetryUntilSuccessful>',
    '<Repeat num_cycles="2">{}</Repeat>',
    '<Timeout msec="25">{}</Timeout>',
    '<Delay delay_msec="5">{}</Delay>',
)


def _random_node(rng: random.Random, depth: int) -> str:
    if depth == 0 or rng.random() < 0.25:
        return rng.choice(_LEAVES).format(ms=rng.choice((0, 10, 30)))
    if rng.random() < 0.35:
        return rng.choice(_DECORATORS).format(_random_node(rng, depth - 1))
    control = rng.choice(_CONTROLS)
    children = "".join(_random_node(rng, depth - 1) for _ in range(rng.randint(1, 4)))
    return f"<{control}>{children}</{control}>"


async def _work(node: aiobt.TreeNode) -> bool:
    """A coroutine action (its tree ticks in the runner, where halts wait for cleanups)."""
    await anyio.sleep(0.008)
    return True


def _random_tree(seed: int) -> aiobt.Tree:
    rng = random.Random(seed)
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Work", _work)
    tree = factory.create_tree_from_text(
        wrap_main(f"<Sequence>{_random_node(rng, 4)}{_random_node(rng, 3)}</Sequence>")
    )
    tree.root_blackboard().set("n", 0)
    return tree


async def _run(tree: aiobt.Tree, seed: int, steps: int = 40) -> None:
    rng = random.Random(seed)
    async with tree:
        for _ in range(steps):
            roll = rng.random()
            try:
                if roll < 0.1:
                    await tree.halt_tree()
                else:
                    await tree.tick_once()
            except aiobt.errors.BehaviorTreeError:
                pass  # a reactive control with two async children: the tree is halted
            await anyio.sleep(rng.choice((0, 0, 0.004, 0.012, 0.05)))
        await tree.halt_tree()


def _per_transition(cls: type[Any]) -> type[Any]:
    """``cls`` fed one transition at a time (BatchLogger's default ``_consume_batch``)."""
    body = {"_consume_batch": BatchLogger._consume_batch}
    return type(f"PerTransition{cls.__name__}", (cls,), body)


def _pair(cls: type[Any], *args: Any) -> tuple[Any, Any]:
    """The batch-path and the transition-path logger of ``cls``, with the same time origin;
    a path in ``args`` gets ``fast-``/``slow-`` before its name."""

    def make(kind: type[Any], prefix: str) -> Any:
        return kind(*(a.with_name(prefix + a.name) if isinstance(a, Path) else a for a in args))

    fast, slow = make(cls, "fast-"), make(_per_transition(cls), "slow-")
    if hasattr(fast, "start_us"):
        slow.start_us = fast.start_us
    return fast, slow


class Lines(StatusChangeLogger):
    def __init__(self, tree: aiobt.Tree) -> None:
        super().__init__(tree)
        self.show_skipped = True
        self.lines: list[tuple[float, str]] = []

    def callback(
        self, timestamp: float, node: aiobt.TreeNode, prev: NodeStatus, status: NodeStatus
    ) -> None:
        self.lines.append((timestamp, f"{node.full_path} {prev.name}->{status.name}"))


class Transitions(BatchLogger):
    def __init__(self, tree: aiobt.Tree) -> None:
        self.lines: list[tuple[float, str]] = []
        super().__init__(tree)

    def consume(self, transitions: Any) -> None:
        for timestamp, node, prev, status in transitions:
            self.lines.append((timestamp, f"{node.full_path} {prev.name}->{status.name}"))


_KINDS = {
    "observer": (TreeObserver, ""),
    "btlog": (FileLogger2, "run.btlog"),
    "sqlite": (SqliteLogger, "run.db3"),
    "jsonl": (JsonLinesLogger, "run.jsonl"),
    "chrome": (ChromeTraceLogger, "run.json"),
}


def _output(logger: Any, kind: str, path: Path) -> Any:
    if kind == "observer":
        return dict(logger.statistics)
    logger.close()
    if kind == "btlog":
        log = read_btlog(path)
        return log.xml, log.transitions
    if kind == "sqlite":
        # closing(): a connection's own `with` does not close it (Python 3.13 warns).
        with contextlib.closing(sqlite3.connect(path)) as db:
            return db.execute("SELECT * FROM Transitions ORDER BY timestamp").fetchall()
    if kind == "jsonl":  # without the header and end lines: they have their own times
        return path.read_text(encoding="utf-8").splitlines()[1:-1]
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("seed", range(12))
async def test_batch_paths_write_what_transition_paths_write(seed: int, tmp_path: Path) -> None:
    await _compare_paths(seed, tmp_path)


async def test_batch_paths_when_patterns_are_forgotten(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A pattern cache too small for a tick: it starts afresh again and again (and the
    TreeObserver counts its pending patterns in as it goes)."""
    monkeypatch.setattr(_segments, "PATTERN_CODES", 8)
    monkeypatch.setattr(tree_observer, "_PENDING_PATTERNS", 2)
    await _compare_paths(5, tmp_path)


async def _compare_paths(seed: int, tmp_path: Path) -> None:
    tree = _random_tree(seed)
    with ExitStack() as stack:
        pairs = {}
        for kind, (cls, name) in _KINDS.items():
            args = (tree, tmp_path / name) if name else (tree,)
            pairs[kind] = _pair(cls, *args)
            for logger in pairs[kind]:
                stack.enter_context(logger)
        lines = Lines(tree)
        transitions = Transitions(tree)
        await _run(tree, seed)
        transitions.flush()
        assert transitions.lines == lines.lines
        assert len(lines.lines) > 20
        for kind, (fast, slow) in pairs.items():
            name = _KINDS[kind][1]
            ours = _output(fast, kind, tmp_path / f"fast-{name}")
            theirs = _output(slow, kind, tmp_path / f"slow-{name}")
            assert ours == theirs, kind
            assert ours, kind


@pytest.mark.parametrize("seed", range(4))
async def test_batch_paths_without_idle_paused_and_late(seed: int, tmp_path: Path) -> None:
    """``transition_to_idle = False``, a logger paused for a while, one attached late."""
    tree = _random_tree(100 + seed)
    jsonl = _pair(JsonLinesLogger, tree, tmp_path / "run.jsonl")
    for logger in jsonl:
        logger.transition_to_idle = False
    observers = _pair(TreeObserver, tree)
    btlog: tuple[Any, ...] = ()
    async with tree:
        for step in range(30):
            if step in (10, 20):
                for observer in observers:
                    observer.enabled = step == 20
            if step == 20:
                btlog = _pair(FileLogger2, tree, tmp_path / "run.btlog")
            with suppress(aiobt.errors.BehaviorTreeError):
                await tree.tick_once()
            await anyio.sleep(0.01)
    assert observers[0].statistics == observers[1].statistics
    logs = [
        _output(logger, "btlog", tmp_path / f"{p}-run.btlog")
        for logger, p in zip(btlog, ("fast", "slow"), strict=True)
    ]
    assert logs[0] == logs[1] and logs[0][1]
    ours, theirs = (
        _output(logger, "jsonl", tmp_path / f"{p}-run.jsonl")
        for logger, p in zip(jsonl, ("fast", "slow"), strict=True)
    )
    assert ours == theirs
    assert ours and all('"status":"IDLE"' not in line for line in ours)
