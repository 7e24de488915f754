"""Runtime behaviours found with aiobt.testing: regression tests for the fixed ones, strict
xfails (whose reasons name the place and the fix) for the others."""

from __future__ import annotations

from collections.abc import Iterator

import anyio
import anyio.lowlevel
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import (
    ScriptedCoroAction,
    VirtualClock,
    explore_cancellation,
    register_scripted,
    wrap_main,
)

from ._examples import load_example

#: More checkpoints than a correct run of these trees needs by far (they need a few dozen).
CHECKPOINT_BUDGET = 10_000


@pytest.fixture
def checkpoint_budget(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """``anyio.lowlevel.checkpoint()`` raises once called more than CHECKPOINT_BUDGET times.

    A loop of checkpoints waiting for something that needs time to pass never ends on virtual
    time (time only moves when no task is ready); the budget turns that hang into an error.
    """
    original = anyio.lowlevel.checkpoint
    calls = 0

    async def counted() -> None:
        nonlocal calls
        calls += 1
        if calls > CHECKPOINT_BUDGET:
            raise RuntimeError(f"spinning: more than {CHECKPOINT_BUDGET} checkpoints")
        await original()

    monkeypatch.setattr(anyio.lowlevel, "checkpoint", counted)
    yield


@pytest.mark.usefixtures("checkpoint_budget")
async def test_timeout_halting_an_action_with_a_slow_cleanup_ends_on_virtual_time(
    virtual_clock: VirtualClock,
) -> None:
    """Found here as a livelock: ``TreeContext.settle()`` waited for the timer task's settle
    with a loop of checkpoints, so virtual time never advanced (and a CPU core spun on a real
    clock). Now it awaits an event; the budget turns a relapse into an error, not a hang."""
    factory = aiobt.BehaviorTreeFactory()
    drive = register_scripted(
        factory, "Drive", ScriptedCoroAction, steps=[(10.0, "SUCCESS")], cleanup=0.25
    )
    tree = factory.create_tree_from_text(
        wrap_main('<Timeout msec="1000"><Drive _onHalted="halted := true"/></Timeout>')
    )
    started = virtual_clock.current_time()
    assert await tree.run() is NodeStatus.FAILURE
    assert virtual_clock.current_time() - started == pytest.approx(1.25)
    assert drive.only.cleanups == 1


@pytest.mark.parametrize(
    "anyio_backend",
    [
        pytest.param(VirtualClock().anyio_backend("asyncio", {"debug": True}), id="asyncio"),
        pytest.param(VirtualClock().anyio_backend("trio"), id="trio"),
    ],
)
async def test_nothing_starts_once_the_cancellation_was_requested() -> None:
    """The demo tree, cancelled at every point: no node starts after the cancellation.

    It once failed on asyncio: a task's end and the caller's cancellation came in the same
    loop step, the wake-up won and one more tick started MoveBase. The tree now checks for
    a pending cancellation after every wait, before ticking."""
    demo = load_example("demo")

    def make_tree() -> aiobt.Tree:
        tree: aiobt.Tree = demo.factory.create_tree_from_text(demo.XML)
        tree.root_blackboard().set("door_closed", True)
        tree.root_blackboard().set("target", "kitchen")
        return tree

    async def run(tree: aiobt.Tree) -> NodeStatus:
        return await tree.run()

    await explore_cancellation(make_tree, run, forbid_late_starts=True)
