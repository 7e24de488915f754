"""The cancellation explorer over every tree of examples/ (the trees of BT.CPP's page on pre-
and post-conditions): cancelled at every tick and at every await of every action, each run
halts every RUNNING node once, runs the cleanups before ``_onHalted``, leaves no task and
lets the cancellation reach the caller."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import anyio
import pytest

import aiobt
from aiobt.testing import explore_cancellation

from ._examples import load_example

Scenario = Callable[[aiobt.Tree], Any]


@dataclass(frozen=True)
class Case:
    """A tree of an example, how it starts, and how the scenario drives it."""

    make_tree: Callable[[], aiobt.Tree]
    scenario: Scenario


async def run_tree(tree: aiobt.Tree) -> aiobt.NodeStatus:
    return await tree.run()


def tree_from(
    make_factory: Callable[[], aiobt.BehaviorTreeFactory], xml: str, **entries: object
) -> Callable[[], aiobt.Tree]:
    def make_tree() -> aiobt.Tree:
        tree = make_factory().create_tree_from_text(xml)
        for key, value in entries.items():
            tree.root_blackboard().set(key, value)
        return tree

    return make_tree


def demo_cases() -> dict[str, Case]:
    demo = load_example("demo")
    return {
        f"demo-door_closed={closed}-{target}": Case(
            tree_from(lambda: demo.factory, demo.XML, door_closed=closed, target=target),
            run_tree,
        )
        for closed, target in ((True, "kitchen"), (False, "moon"))
    }


def door_cases() -> dict[str, Case]:
    door = load_example("door_skip_if")
    return {
        f"door-{name}-door_closed={closed}": Case(
            tree_from(door.make_factory, xml, door_closed=closed), run_tree
        )
        for name, xml in (("fallback", door.PREVIOUS_APPROACH), ("skipIf", door.WITH_SKIP_IF))
        for closed in (True, False)
    }


def move_base_cases() -> dict[str, Case]:
    move = load_example("move_base_post_conditions")
    return {
        f"move_base-{name}-{target}": Case(
            tree_from(move.make_factory, xml, target=target), run_tree
        )
        for name, xml in (("previous", move.PREVIOUS_VERSION), ("new", move.NEW_IMPLEMENTATION))
        for target in ("kitchen", "moon")
    }


def error_code_cases() -> dict[str, Case]:
    errors = load_example("error_codes")
    return {
        f"error_codes-{target}": Case(
            tree_from(errors.make_factory, errors.XML, target=target), run_tree
        )
        for target in errors.OUTCOMES
    }


def landing_cases() -> dict[str, Case]:
    landing = load_example("landing_states")
    state = landing.FlightState
    starts = ((state.FLYING, 10.0), (state.DO_LANDING, 5.0), (state.LANDED, 0.0))
    cases = {
        f"landing-{start.name}": Case(
            tree_from(landing.make_factory, landing.MISSION, state=start, altitude=altitude),
            run_tree,
        )
        for start, altitude in starts
    }
    cases["landing-reordered"] = Case(
        tree_from(
            landing.make_factory, landing.REORDERED_MISSION, state=state.FLYING, altitude=10.0
        ),
        run_tree,
    )
    return cases


def battery_cases() -> dict[str, Case]:
    """The battery monitor runs next to the tree, as in the example's ``run_tree``."""
    battery = load_example("battery_precondition")
    robots: dict[aiobt.Tree, Any] = {}

    def make(tree_id: str, battery_ok: bool) -> Callable[[], aiobt.Tree]:
        def make_tree() -> aiobt.Tree:
            robot = battery.Robot()
            xml = (
                f'<root BTCPP_format="4"><BehaviorTree ID="{tree_id}">'
                f"{battery.TREES[tree_id]}</BehaviorTree></root>"
            )
            tree: aiobt.Tree = battery.make_factory(robot).create_tree_from_text(xml)
            tree.root_blackboard().set("battery_ok", battery_ok)
            robots[tree] = robot
            return tree

        return make_tree

    async def with_monitor(tree: aiobt.Tree) -> aiobt.NodeStatus:
        async with anyio.create_task_group() as group:
            group.start_soon(battery.battery_monitor, tree, robots.pop(tree))
            status = await tree.run()
            group.cancel_scope.cancel()
        return status

    return {
        f"battery-{tree_id}-battery_ok={ok}": Case(make(tree_id, ok), with_monitor)
        for tree_id, ok in (
            ("WithPrecondition", False),
            ("WithSuccessIf", False),
            ("WithSuccessIf", True),
            ("WithWhile", False),
        )
    }


CASES: dict[str, Case] = {
    **demo_cases(),
    **door_cases(),
    **move_base_cases(),
    **error_code_cases(),
    **landing_cases(),
    **battery_cases(),
}


@pytest.mark.parametrize("name", list(CASES))
async def test_example_tree_survives_cancellation_at_every_point(name: str) -> None:
    """Zero violations, and every point is reached again when the run is repeated."""
    case = CASES[name]
    report = await explore_cancellation(case.make_tree, case.scenario)
    assert report.points
    assert "not reached" not in report.outcomes()
    assert report.cancelled > 0


@pytest.mark.parametrize("name", list(CASES))
async def test_example_tree_survives_native_cancellation_at_every_point(
    name: str, anyio_backend: Any
) -> None:
    """asyncio's own ``task.cancel()`` at every point, with the strict invariants: nothing
    starts once the cancellation was requested, and no node is ticked while a halted
    action's cleanup runs (the explorer checks the latter on every run)."""
    if anyio_backend[0] != "asyncio":
        pytest.skip("native cancellation is asyncio's")
    case = CASES[name]
    report = await explore_cancellation(
        case.make_tree, case.scenario, native=True, forbid_late_starts=True
    )
    assert report.points
    assert report.cancelled > 0
