"""Halting a coroutine action, the ways BT.CPP has no twin for (differential ones:
``tests/nodes/test_halt_in_tick_oracle.py``), and the faults found by attacking the halt
path. Every test runs on asyncio and trio, on virtual time: durations below are virtual
seconds, exact and independent of the machine's load.
"""

from __future__ import annotations

import asyncio
import random
import subprocess
import sys
import textwrap
from typing import Any

import anyio
import anyio.lowlevel
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import VirtualClock, wrap_main

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

pytestmark = pytest.mark.parametrize(
    "anyio_backend",
    [
        pytest.param(VirtualClock().anyio_backend("asyncio", {"debug": True}), id="asyncio"),
        pytest.param(VirtualClock().anyio_backend("trio"), id="trio"),
    ],
)

#: Ticked right after the halt: what it sees of the cleanup and of _onHalted.
REPORT = '<Script code="seen_aborted := aborted; seen_cleaned := cleaned"/>'


def make_factory(events: list[str], halt_timeout: float = 1.0) -> aiobt.BehaviorTreeFactory:
    """``Survey`` runs until halted; its cleanup takes 0.05 s (shielded) and writes
    ``cleaned``. ``Boom`` raises after 0.01 s."""
    factory = aiobt.BehaviorTreeFactory(halt_timeout=halt_timeout)

    async def survey(node: Any) -> bool:
        events.append(f"{node.name} started")
        try:
            await anyio.sleep_forever()
        finally:
            with anyio.CancelScope(shield=True):
                await anyio.sleep(0.05)
            node.config.blackboard.set("cleaned", True)
            events.append(f"{node.name} cleaned")
        return True

    async def boom(node: Any) -> bool:
        await anyio.sleep(0.01)
        raise RuntimeError("boom")

    factory.register_simple_action("Survey", survey)
    factory.register_simple_action("Boom", boom)
    return factory


def make_tree(factory: aiobt.BehaviorTreeFactory, body: str, **values: object) -> aiobt.Tree:
    tree = factory.create_tree_from_text(wrap_main(body))
    bb = tree.root_blackboard()
    for key, value in {
        "aborted": False,
        "cleaned": False,
        "seen_aborted": False,
        "seen_cleaned": False,
        "go": True,
        **values,
    }.items():
        bb.set(key, value)
    return tree


def seen(tree: aiobt.Tree) -> tuple[object, object]:
    bb = tree.root_blackboard()
    return bb.get("seen_aborted"), bb.get("seen_cleaned")


async def test_precondition_turning_false_halts_then_the_next_node_sees_it() -> None:
    """Precondition follows the seed page (checked on every tick, docs/differences.md), so
    this one has no BT.CPP twin."""
    events: list[str] = []
    tree = make_tree(
        make_factory(events),
        '<Sequence><Precondition if="go" else="SUCCESS">'
        '<Survey name="s" _onHalted="aborted := true"/></Precondition>' + REPORT + "</Sequence>",
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        tree.root_blackboard().set("go", False)
        assert await tree.tick_exactly_once() is SUCCESS
    assert seen(tree) == (True, True)


async def test_try_catch_runs_its_catch_after_the_halted_try_block_cleaned_up() -> None:
    events: list[str] = []
    tree = make_tree(
        make_factory(events),
        '<TryCatch catch_on_halt="true"><Sequence><Survey name="s" _onHalted="aborted := true"/>'
        "</Sequence>" + REPORT + "</TryCatch>",
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
    assert events == ["s started", "s cleaned"]
    assert tree.root_blackboard().get("aborted") is True
    assert seen(tree) == (True, True)


async def test_try_catch_ticks_its_catch_after_the_failing_try_block_was_halted() -> None:
    """A try child fails while another runs (a Parallel): the running one is halted, its
    cleanup and ``_onHalted`` done, before the catch child is ticked."""
    events: list[str] = []
    tree = make_tree(
        make_factory(events),
        '<TryCatch><Parallel success_count="2" failure_count="1">'
        '<Survey name="s" _onHalted="aborted := true"/>'
        '<Precondition if="!go" else="RUNNING"><AlwaysFailure/></Precondition></Parallel>'
        + REPORT
        + "</TryCatch>",
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        tree.root_blackboard().set("go", False)
        assert await tree.tick_exactly_once() is FAILURE
    assert events == ["s started", "s cleaned"]
    assert seen(tree) == (True, True)


async def test_cancelling_the_caller_during_a_cleanup_finishes_it_and_ticks_nothing_more() -> None:
    """The caller is cancelled while the tick waits for a halted action's cleanup: the
    cleanup and ``_onHalted`` complete, no node is ticked after it (no ``after``), and the
    cancellation reaches the caller."""
    events: list[str] = []
    tree = make_tree(
        make_factory(events),
        '<Sequence><ForceSuccess><ReactiveSequence><ScriptCondition code="go"/>'
        '<Survey name="s" _onHalted="aborted := true"/></ReactiveSequence></ForceSuccess>'
        '<Script code="after := true"/></Sequence>',
        after=False,
    )
    async with anyio.create_task_group() as group:

        async def stop_then_cancel() -> None:
            await anyio.sleep(1)
            tree.root_blackboard().set("go", False)  # wakes the tree: the halt starts
            await anyio.sleep(0.02)  # inside the 0.05 s cleanup
            scope.cancel()

        with anyio.CancelScope() as scope:
            group.start_soon(stop_then_cancel)
            await tree.run()
        assert scope.cancelled_caught
    bb = tree.root_blackboard()
    assert events == ["s started", "s cleaned"]
    assert bb.get("aborted") is True
    assert bb.get("after") is False


async def test_a_cancelled_action_is_not_a_failure() -> None:
    """Cancelling the caller ends the action's task from outside: it has no result, its
    ``_onFailure`` does not run and the next node does not start (it once did on trio)."""
    events: list[str] = []
    tree = make_tree(
        make_factory(events),
        '<Sequence><Survey name="s" _onFailure="failed := true"/>'
        '<Script code="after := true"/></Sequence>',
        failed=False,
        after=False,
    )
    with anyio.move_on_after(1) as scope:
        await tree.run()
    assert scope.cancelled_caught
    bb = tree.root_blackboard()
    assert (bb.get("failed"), bb.get("after")) == (False, False)
    assert events == ["s started", "s cleaned"]


async def test_an_exception_elsewhere_halts_first_and_the_error_names_its_node() -> None:
    events: list[str] = []
    tree = make_tree(
        make_factory(events),
        '<Parallel><Survey name="s" _onHalted="aborted := true"/><Boom name="b"/></Parallel>',
    )
    with pytest.raises(aiobt.NodeExecutionError) as info:
        await tree.run()
    assert info.value.node_path == "b"
    assert events == ["s started", "s cleaned"]
    assert tree.root_blackboard().get("aborted") is True


async def test_a_raising_on_halted_does_not_stop_the_others() -> None:
    """A StatefulActionNode whose ``on_halted()`` raises: every other RUNNING node is still
    halted (its cleanup and ``_onHalted`` done), all end IDLE, and the error is a
    ``NodeExecutionError`` naming that node."""
    events: list[str] = []
    factory = make_factory(events)

    class Bad(aiobt.StatefulActionNode):
        def on_start(self) -> NodeStatus:
            return RUNNING

        def on_running(self) -> NodeStatus:
            return RUNNING

        def on_halted(self) -> None:
            raise ValueError("cannot stop")

    factory.register_node_type("Bad", Bad)
    tree = make_tree(
        factory,
        '<Parallel><Bad name="bad" _onHalted="bad_halted := true"/>'
        '<Survey name="s" _onHalted="aborted := true"/></Parallel>',
        bad_halted=False,
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        with pytest.raises(aiobt.NodeExecutionError, match="cannot stop") as info:
            await tree.halt_tree()
        assert info.value.node_path == "bad"
        assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())
    bb = tree.root_blackboard()
    assert (bb.get("bad_halted"), bb.get("aborted")) == (True, True)
    assert events == ["s started", "s cleaned"]


async def test_an_error_in_a_halted_actions_own_task_group_names_the_node() -> None:
    """The action's own task group raises during its cleanup: the halt raises a
    ``NodeExecutionError`` naming the node on both backends (trio once left a nested
    exception group for the scope's exit)."""
    factory = aiobt.BehaviorTreeFactory()

    async def child() -> None:
        try:
            await anyio.sleep_forever()
        finally:
            raise ValueError("child failed in its cleanup")

    async def grouped(node: Any) -> bool:
        async with anyio.create_task_group() as group:
            group.start_soon(child)
            await anyio.sleep_forever()
        return True

    factory.register_simple_action("Grouped", grouped)
    tree = factory.create_tree_from_text(wrap_main('<Grouped name="g"/>'))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.halt_tree()
    assert info.value.node_path == "g"
    assert "child failed in its cleanup" in repr(info.value.__cause__)


@pytest.mark.parametrize("fatal", [KeyboardInterrupt, SystemExit])
async def test_keyboard_interrupt_and_system_exit_halt_then_propagate_as_they_are(
    fatal: type[BaseException],
) -> None:
    events: list[str] = []
    factory = make_factory(events)

    async def leave(node: Any) -> bool:
        await anyio.sleep(0.01)
        raise fatal(3)

    factory.register_simple_action("Leave", leave)
    tree = make_tree(factory, '<Parallel><Survey name="s"/><Leave/></Parallel>')
    with pytest.raises(fatal) as info:
        await tree.run()
    assert type(info.value) is fatal
    assert info.value.args == (3,)
    assert events == ["s started", "s cleaned"]


async def test_shields_inside_actions_are_respected_by_halts() -> None:
    """200 seeded trials: an action with a shielded part in its cleanup, halted at a random
    moment; the shielded part always runs to its end (asyncio once cut 317 of 500)."""
    rng = random.Random(1234)
    cut = 0
    for _ in range(200):
        done: list[bool] = []
        factory = aiobt.BehaviorTreeFactory()
        before = rng.randrange(0, 4)
        inside = rng.randrange(1, 4)

        async def careful(
            node: Any, before: int = before, inside: int = inside, done: list[bool] = done
        ) -> bool:
            try:
                for _ in range(before):
                    await anyio.lowlevel.checkpoint()
                await anyio.sleep_forever()
            finally:
                with anyio.CancelScope(shield=True):
                    for _ in range(inside):
                        await anyio.lowlevel.checkpoint()
                    done.append(True)
            return True

        factory.register_simple_action("Careful", careful)
        tree = factory.create_tree_from_text(wrap_main("<Careful/>"))
        async with tree:
            assert await tree.tick_exactly_once() is RUNNING
            for _ in range(rng.randrange(0, 5)):
                await anyio.lowlevel.checkpoint()
            await tree.halt_tree()
        cut += not done
    assert cut == 0


def test_sys_exit_in_an_action_exits_with_its_code(anyio_backend: Any) -> None:
    """A program whose action calls ``sys.exit(3)`` exits with status 3 (trio once made it 1
    through an exception group)."""
    backend = anyio_backend[0]
    program = textwrap.dedent(
        f"""
        import sys, anyio, aiobt
        from aiobt.testing import wrap_main

        async def leave(node):
            await anyio.sleep(0)
            sys.exit(3)

        async def main():
            factory = aiobt.BehaviorTreeFactory()
            factory.register_simple_action("Leave", leave)
            await factory.create_tree_from_text(wrap_main("<Leave/>")).run()

        anyio.run(main, backend={backend!r})
        """
    )
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, timeout=60)
    assert done.returncode == 3, done.stderr.decode()


async def test_a_native_cancellation_during_a_cleanup_waits_for_it(anyio_backend: Any) -> None:
    """asyncio only: ``task.cancel()`` and ``asyncio.timeout()`` reach the tree while it waits
    for a halted action's cleanup; the wait is kept (cleanup, then ``_onHalted``), the tree
    is halted, no task is left, and the caller gets ``CancelledError`` / ``TimeoutError``."""
    if anyio_backend[0] != "asyncio":
        pytest.skip("native asyncio cancellation")
    for how in ("cancel", "timeout") if sys.version_info >= (3, 11) else ("cancel",):
        events: list[str] = []
        tree = make_tree(
            make_factory(events),
            '<Sequence><ForceSuccess><ReactiveSequence><ScriptCondition code="go"/>'
            '<Survey name="s" _onHalted="aborted := true"/></ReactiveSequence></ForceSuccess>'
            '<Script code="after := true"/></Sequence>',
            after=False,
        )
        before = set(asyncio.all_tasks())

        async def drive(tree: aiobt.Tree = tree) -> None:
            await tree.run()

        if how == "cancel":
            task = asyncio.get_running_loop().create_task(drive())
            await asyncio.sleep(1)
            tree.root_blackboard().set("go", False)
            await asyncio.sleep(0.02)  # inside the cleanup
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
        else:

            async def stop_later(tree: aiobt.Tree = tree) -> None:
                await asyncio.sleep(1)
                tree.root_blackboard().set("go", False)

            stopper = asyncio.get_running_loop().create_task(stop_later())
            with pytest.raises(TimeoutError):
                async with asyncio.timeout(1.02):  # type: ignore[attr-defined,unused-ignore]
                    await drive()
            await stopper
        bb = tree.root_blackboard()
        assert events == ["s started", "s cleaned"], how
        assert (bb.get("aborted"), bb.get("after")) == (True, False), how
        assert set(asyncio.all_tasks()) <= before, how
