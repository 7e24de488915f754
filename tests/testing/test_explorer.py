"""The cancellation explorer finds each kind of violation, reports it readably, and is
deterministic; correct trees pass it."""

from __future__ import annotations

import asyncio
import pickle
from collections.abc import Callable
from typing import Any

import anyio
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import (
    CancellationViolation,
    InterruptionPoint,
    ScriptedAction,
    ScriptedCoroAction,
    explore_cancellation,
    register_scripted,
    wrap_main,
)

SUCCESS = NodeStatus.SUCCESS


async def run_tree(tree: aiobt.Tree) -> NodeStatus:
    return await tree.run()


async def poll_tree(tree: aiobt.Tree) -> NodeStatus:
    return await tree.tick_while_running()


def scripted_tree(body: str, **leaves: Any) -> Callable[[], aiobt.Tree]:
    """A tree of ``body`` whose leaf types are ``ScriptedCoroAction``s with these steps."""

    def make_tree() -> aiobt.Tree:
        factory = aiobt.BehaviorTreeFactory()
        for type_id, steps in leaves.items():
            register_scripted(factory, type_id, ScriptedCoroAction, steps=steps, cleanup=0.5)
        return factory.create_tree_from_text(wrap_main(body))

    return make_tree


# -- correct trees --------------------------------------------------------------------------
async def test_sequence_of_actions_passes_with_every_point_cancelled() -> None:
    make_tree = scripted_tree(
        '<Sequence><Go _onHalted="stopped := true"/><Park/></Sequence>',
        Go=[(1.0, SUCCESS)],
        Park=[(2.0, SUCCESS)],
    )
    report = await explore_cancellation(make_tree, run_tree)
    assert report.reference.outcome == "returned"
    assert InterruptionPoint("await", 1, "Go::2") in report.points
    assert InterruptionPoint("await", 1, "Park::3") in report.points
    assert InterruptionPoint("tick", 1) in report.points
    assert report.cancelled == len(report.points) - report.outcomes().get("returned", 0)
    assert not report.violations
    assert str(report).endswith("0 violating runs")


async def test_reactive_tree_with_polled_and_coroutine_leaves_passes() -> None:
    def make_tree() -> aiobt.Tree:
        factory = aiobt.BehaviorTreeFactory()
        register_scripted(factory, "Check", ScriptedAction, returns=["RUNNING", "SUCCESS"])
        register_scripted(factory, "Move", ScriptedCoroAction, steps=[(0.05, SUCCESS)])
        body = (
            '<ReactiveSequence><Check/><Timeout msec="1000"><Move _onHalted="h := 1"/>'
            "</Timeout></ReactiveSequence>"
        )
        return factory.create_tree_from_text(wrap_main(body))

    report = await explore_cancellation(make_tree, poll_tree)
    assert len(report.points) > 5
    assert not report.violations


async def test_parallel_runs_are_deterministic() -> None:
    """Two actions ending at the same instant: trio's scheduling order is seeded, so every
    exploration gives the same traces."""
    make_tree = scripted_tree(
        '<Parallel success_count="2" failure_count="1"><A/><B/></Parallel>',
        A=[(1.0, SUCCESS)],
        B=[(1.0, SUCCESS)],
    )
    first = await explore_cancellation(make_tree, run_tree)
    second = await explore_cancellation(make_tree, run_tree)
    assert first.points == second.points
    assert [r.trace for r in first.results] == [r.trace for r in second.results]


async def test_max_points_explores_the_first_points_only() -> None:
    make_tree = scripted_tree("<Sequence><A/><A/></Sequence>", A=[(1.0, SUCCESS)])
    report = await explore_cancellation(make_tree, run_tree, max_points=2)
    assert len(report.results) == 2
    assert report.points == [r.point for r in report.results]


# -- what it finds --------------------------------------------------------------------------
class CarelessDecorator(aiobt.DecoratorNode):
    """Broken on purpose: its halt resets the child instead of halting it."""

    def tick(self) -> NodeStatus:
        return self.child.execute_tick()

    def halt(self) -> None:
        self.child.reset_status()
        self.reset_status()


async def test_a_reset_instead_of_a_halt_is_reported() -> None:
    def make_tree() -> aiobt.Tree:
        factory = aiobt.BehaviorTreeFactory()
        factory.register_node_type("Careless", CarelessDecorator)
        register_scripted(factory, "Move", ScriptedAction, returns=["RUNNING", "SUCCESS"])
        return factory.create_tree_from_text(wrap_main("<Careless><Move/></Careless>"))

    with pytest.raises(CancellationViolation) as caught:
        await explore_cancellation(make_tree, poll_tree)
    violation = caught.value
    assert violation.point == InterruptionPoint("tick", 1)
    assert violation.problems[0] == (
        "'Move::2' went from RUNNING to IDLE without being halted: its halt, "
        "cleanup and _onHalted were skipped"
    )
    report = str(violation)
    assert report.startswith("cancelling at point 1 of 2 (after tick 1, ")
    assert "** cancelled from outside (after tick 1)" in report
    assert "halt Careless::1" in report


class HastyAction(aiobt.CoroActionNode):
    """Broken on purpose: its halt cancels the task but does not make the tree wait for it,
    so ``_onHalted`` runs while the cleanup is still going on."""

    async def run(self) -> object:
        try:
            await anyio.sleep(10)
        except anyio.get_cancelled_exc_class():
            with anyio.CancelScope(shield=True):
                await anyio.sleep(1)
            raise
        return True

    def halt(self) -> None:
        run = self._run
        if run is not None:
            self._run = None
            run.cancel()
        self.reset_status()


async def test_on_halted_before_the_cleanup_is_reported() -> None:
    def make_tree() -> aiobt.Tree:
        factory = aiobt.BehaviorTreeFactory()
        factory.register_node_type("Hasty", HastyAction)
        return factory.create_tree_from_text(wrap_main('<Hasty _onHalted="stopped := true"/>'))

    with pytest.raises(CancellationViolation) as caught:
        await explore_cancellation(make_tree, run_tree)
    assert caught.value.problems[0] == (
        "the _onHalted of 'Hasty::1' ran before the cleanup of the halted coroutine of "
        "'Hasty::1' had finished"
    )


async def stubborn(node: aiobt.TreeNode) -> bool:
    """Takes an hour to stop: longer than the tree's halt timeout."""
    try:
        await anyio.sleep(10)
    except anyio.get_cancelled_exc_class():
        with anyio.CancelScope(shield=True):
            await anyio.sleep(3600)
        raise
    return True


async def test_a_halt_timeout_is_reported() -> None:
    def make_tree() -> aiobt.Tree:
        factory = aiobt.BehaviorTreeFactory(halt_timeout=1.0)
        factory.register_simple_action("Stubborn", stubborn)
        return factory.create_tree_from_text(wrap_main("<Stubborn/>"))

    async def scenario(tree: aiobt.Tree) -> None:
        async with tree:
            await tree.tick_once()
            await anyio.sleep(0.5)
            await tree.halt_tree()

    with pytest.raises(CancellationViolation) as caught:
        await explore_cancellation(make_tree, scenario)
    assert caught.value.point is None
    assert caught.value.problems == [
        "the scenario raised HaltTimeoutError: node 'Stubborn::1' [Stubborn] was halted but "
        "its task \"aiobt action 'Stubborn::1'\" did not finish within the halt timeout of "
        "1 s: does it catch the cancellation and keep running?"
    ]


async def test_a_scenario_turning_the_cancellation_into_an_error_is_reported() -> None:
    async def scenario(tree: aiobt.Tree) -> NodeStatus:
        try:
            return await tree.run()
        except anyio.get_cancelled_exc_class():
            raise RuntimeError("request aborted") from None

    make_tree = scripted_tree("<A/>", A=[(1.0, SUCCESS)])
    with pytest.raises(CancellationViolation, match="RuntimeError: request aborted instead"):
        await explore_cancellation(make_tree, scenario)


async def test_a_returned_result_with_the_cancellation_still_pending_is_accepted() -> None:
    """Level-triggered cancellation: a scenario that catches it and returns still leaves it
    pending, and the caller's next checkpoint raises it."""

    async def scenario(tree: aiobt.Tree) -> str:
        try:
            await tree.run()
        except anyio.get_cancelled_exc_class():
            return "swallowed"
        return "done"

    make_tree = scripted_tree("<A/>", A=[(1.0, SUCCESS)])
    report = await explore_cancellation(make_tree, scenario)
    assert report.outcomes().get("returned", 0) >= 1
    assert any(
        "the cancellation was still pending" in line
        for result in report.results
        for line in result.trace
    )


async def test_a_task_left_behind_is_reported() -> None:
    leaked: list[asyncio.Task[None]] = []

    async def leaky(node: aiobt.TreeNode) -> bool:
        await anyio.sleep(0.1)
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            import trio

            trio.lowlevel.spawn_system_task(trio.sleep, 3600, name="forgotten")
        else:
            leaked.append(loop.create_task(asyncio.sleep(3600), name="forgotten"))
        return True

    def make_tree() -> aiobt.Tree:
        factory = aiobt.BehaviorTreeFactory()
        factory.register_simple_action("Leaky", leaky)
        return factory.create_tree_from_text(wrap_main("<Leaky/>"))

    try:
        with pytest.raises(CancellationViolation) as caught:
            await explore_cancellation(make_tree, run_tree)
    finally:
        for task in leaked:
            task.cancel()
        if leaked:
            await asyncio.wait(leaked)
    assert caught.value.point is None  # found in the run without cancellation
    assert caught.value.problems == ["1 task(s) started during the run are still alive: forgotten"]
    assert str(caught.value).startswith("the run without cancellation (")


def test_violation_pickles_with_its_report() -> None:
    from aiobt.testing import PointResult

    result = PointResult(InterruptionPoint("await", 2, "Seq/Move"), "raised", ["boom"], ["x"])
    violation = CancellationViolation(result, 3, 7)
    copy = pickle.loads(pickle.dumps(violation))
    assert str(copy) == str(violation)
    assert str(violation).startswith("cancelling at point 3 of 7 (await 2 of 'Seq/Move', ")
    assert isinstance(copy, AssertionError)
