"""Blackboard writes from other threads (issue 12): refused while a tree using the blackboard
runs, allowed before and after; the way in from a worker thread is the event loop.

Both backends behave the same: before, asyncio stored the value and never woke the tree
while trio stored it and then raised "must be called from async context".
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import anyio
import anyio.from_thread
import anyio.to_thread
import pytest

import aiobt
from aiobt import Blackboard, NodeStatus, TreeStateError

pytestmark = pytest.mark.anyio

#: RUNNING until ``done`` is 1: the tree then needs a wake-up to notice the write.
WAITS_FOR_DONE = (
    '<root BTCPP_format="4"><BehaviorTree ID="M"><ReactiveFallback>'
    '<ScriptCondition code="done == 1"/><Sleep msec="3600000"/>'
    "</ReactiveFallback></BehaviorTree></root>"
)


def _in_plain_thread(write: Callable[[], None]) -> BaseException | None:
    """Run ``write`` in a new ``threading.Thread``; what it raised, if anything."""
    errors: list[BaseException] = []

    def target() -> None:
        try:
            write()
        except BaseException as exc:
            errors.append(exc)

    thread = threading.Thread(target=target)
    thread.start()
    thread.join()
    return errors[0] if errors else None


def _message(operation: str, key: str) -> str:
    return (
        f"Blackboard.{operation}('{key}') was called from a thread that runs no event loop "
        "while a tree using this blackboard is running: the write would race with the tree's "
        "ticks and could not wake it. Write from the event loop's thread, e.g. "
        f"anyio.from_thread.run_sync(bb.{operation}, ...) in a thread started by "
        "anyio.to_thread.run_sync"
    )


async def test_plain_thread_write_while_the_tree_runs_is_refused() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(WAITS_FOR_DONE)
    bb = tree.root_blackboard()
    bb.set("done", 0)
    async with tree:
        assert await tree.tick_once() is NodeStatus.RUNNING
        error = await anyio.to_thread.run_sync(_in_plain_thread, lambda: bb.set("done", 1))
        assert isinstance(error, TreeStateError)
        assert str(error) == _message("set", "done")
        error = await anyio.to_thread.run_sync(_in_plain_thread, lambda: bb.unset("done"))
        assert isinstance(error, TreeStateError)
        assert str(error) == _message("unset", "done")
        assert bb.get("done") == 0  # nothing was written
        assert await tree.tick_once() is NodeStatus.RUNNING


async def test_worker_thread_write_through_the_loop_wakes_the_tree() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(WAITS_FOR_DONE)
    bb = tree.root_blackboard()
    bb.set("done", 0)

    def worker() -> None:
        anyio.from_thread.run_sync(bb.set, "done", 1)

    async def write_soon() -> None:
        await anyio.to_thread.run_sync(worker)

    async with tree, anyio.create_task_group() as group:
        assert await tree.tick_once() is NodeStatus.RUNNING
        group.start_soon(write_soon)
        with anyio.fail_after(30):  # a guard only: the write wakes the tree at once
            assert await tree.tick_while_running(sleep=None) is NodeStatus.SUCCESS


async def test_plain_thread_write_before_and_after_the_tree_runs_is_allowed() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(WAITS_FOR_DONE)
    bb = tree.root_blackboard()
    assert await anyio.to_thread.run_sync(_in_plain_thread, lambda: bb.set("done", 1)) is None
    assert await tree.run() is NodeStatus.SUCCESS
    assert await anyio.to_thread.run_sync(_in_plain_thread, lambda: bb.set("done", 2)) is None
    assert bb.get("done") == 2


async def test_plain_thread_write_to_an_unwatched_blackboard_is_allowed() -> None:
    bb = Blackboard.create()
    assert await anyio.to_thread.run_sync(_in_plain_thread, lambda: bb.set("x", 1)) is None
    assert bb.get("x") == 1


def test_plain_thread_write_without_any_event_loop_is_allowed() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(WAITS_FOR_DONE)
    bb = tree.root_blackboard()
    assert _in_plain_thread(lambda: bb.set("done", 1)) is None
    assert bb.get("done") == 1
