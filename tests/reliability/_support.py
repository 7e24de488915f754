"""Shared by the reliability tests: hypothesis settings, the "aiobt error or success" oracle,
a bounded tree runner and the task-leak check."""

from __future__ import annotations

__all__ = (
    "DEFAULT_EXAMPLES",
    "HANG_LIMIT",
    "RETICK_WINDOW",
    "SLOW_EXAMPLES",
    "SLOW_TIMEOUT",
    "TaskSnapshot",
    "assert_aiobt_error",
    "fuzz_default",
    "fuzz_slow",
    "on_asyncio",
    "run_briefly",
    "wrap",
)

import asyncio
from typing import Any

import anyio
import anyio.lowlevel
from hypothesis import HealthCheck, settings

import aiobt
from aiobt import NodeStatus, StatusChangeLogger, TreeNode

#: Examples per fuzz target in the default run, and in the run selected by ``-m slow``.
DEFAULT_EXAMPLES = 200
SLOW_EXAMPLES = 10_000
#: pytest-timeout for one slow fuzz test (the project default of 120 s is for ordinary tests).
SLOW_TIMEOUT = 600
#: Seconds one fuzz example may take before it counts as a hang.
HANG_LIMIT = 5.0

#: Documents are large and slow to generate by design.
_HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large]

#: The default run: the same examples on every run (no database, no randomness).
fuzz_default = settings(
    max_examples=DEFAULT_EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=_HEALTH,
)
#: The slow run: fresh random examples each time; a failure prints its reproduction blob.
fuzz_slow = settings(
    max_examples=SLOW_EXAMPLES,
    deadline=None,
    derandomize=False,
    print_blob=True,
    suppress_health_check=_HEALTH,
)


def wrap(body: str, tree_id: str = "Main") -> str:
    """A one-tree BT.CPP 4 document around ``body``."""
    return f'<root BTCPP_format="4"><BehaviorTree ID="{tree_id}">{body}</BehaviorTree></root>'


def assert_aiobt_error(error: BaseException) -> None:
    """``error`` is an exception aiobt raises on purpose, and so is every exception it was
    raised ``from``: the fuzzed trees hold built-in nodes only, so a ``KeyError`` or
    ``TypeError`` as the cause of a ``NodeExecutionError`` is a runtime bug, not user code."""
    chain: list[BaseException] = []
    current: BaseException | None = error
    while current is not None and len(chain) < 20:
        chain.append(current)
        current = current.__cause__
    for link in chain:
        if not isinstance(link, aiobt.BehaviorTreeError):
            names = " <- ".join(type(e).__name__ for e in chain)
            raise AssertionError(
                f"not an aiobt error: {type(link).__name__}: {link!r} (chain: {names})"
            ) from error
    assert str(error), f"{type(error).__name__} without a message"


def on_asyncio() -> bool:
    """True when the running backend is asyncio."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return False
    return asyncio.current_task() is not None


class TaskSnapshot:
    """The asyncio tasks alive when created; ``new()`` lists the ones started since that are
    still alive. On trio there is nothing to list: a nursery cannot exit before its tasks."""

    def __init__(self) -> None:
        self.asyncio = on_asyncio()
        self.before: set[asyncio.Task[Any]] = set(asyncio.all_tasks()) if self.asyncio else set()

    def new(self) -> set[asyncio.Task[Any]]:
        if not self.asyncio:
            return set()
        return {task for task in asyncio.all_tasks() if task not in self.before}

    async def assert_none_left(self) -> None:
        # A task whose cancellation was delivered may need one loop iteration to finish.
        await anyio.lowlevel.checkpoint()
        left = self.new()
        assert not left, f"tasks left after the tree's scope: {left}"


#: Seconds one ``tick_once()`` may take before the tree counts as re-ticking forever.
RETICK_WINDOW = 0.5
#: Status changes during that window that tell re-ticking (busy) from a hang (stuck).
_BUSY_CHANGES = 1000


class _ChangeCounter(StatusChangeLogger):
    def __init__(self, tree: aiobt.Tree) -> None:
        super().__init__(tree)
        self.count = 0

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        self.count += 1


async def run_briefly(tree: aiobt.Tree, ticks: int, window: float | None) -> str:
    """Tick ``tree`` inside its scope, bounded by :data:`HANG_LIMIT` (a hang fails the test
    with ``TimeoutError``, which is no aiobt error); return the last status's name,
    ``"cancelled"`` or ``"re-ticking"``.

    ``window is None``: up to ``ticks`` calls of ``tick_once()``, a checkpoint between them.
    Otherwise ``tick_while_running()`` for at most ``window`` seconds, then cancelled: the
    cancellation must halt the tree like any other exit.

    Known gap, filtered here (docs/reliability.md; ``test_fuzz_xml.py::
    test_tick_once_returns_when_every_tick_asks_for_another`` is its xfail): like BT.CPP's
    ``tickOnce()``, ``tick_once()`` ticks again as long as a node asked for a wake-up, so a
    tree that asks on every tick (``Repeat num_cycles="-1"`` over an async child) never
    returns. A ``tick_once()`` still running after :data:`RETICK_WINDOW` is accepted only if
    the tree kept changing statuses meanwhile (busy re-ticking), not if it was stuck.
    """
    snapshot = TaskSnapshot()
    outcome = "cancelled"
    changes = _ChangeCounter(tree)
    with anyio.fail_after(HANG_LIMIT), changes:
        async with tree:
            if window is None:
                for _ in range(ticks):
                    before = changes.count
                    with anyio.move_on_after(RETICK_WINDOW) as bound:
                        outcome = (await tree.tick_once()).name
                    if bound.cancelled_caught:
                        busy = changes.count - before
                        assert busy > _BUSY_CHANGES, f"tick_once() stuck ({busy} changes)"
                        outcome = "re-ticking"
                        break
                    if outcome != "RUNNING":
                        break
                    await anyio.lowlevel.checkpoint()
            else:
                with anyio.move_on_after(window):
                    outcome = (await tree.tick_while_running(sleep=0.001)).name
    await snapshot.assert_none_left()
    for node in tree.iter_nodes():
        assert node.status is NodeStatus.IDLE, f"{node.full_path} left {node.status.name}"
    return outcome
