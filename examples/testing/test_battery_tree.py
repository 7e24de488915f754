"""Testing a tree the way a service that embeds it would: the battery tree of BT.CPP's page on
pre- and post-conditions (examples/battery_precondition.py), with ``aiobt.testing``.

MoveToGoal drives through a navigation client; the Precondition, checked on every tick,
halts it when the battery runs low and waits for the charge, and a 30 s Timeout bounds the
drive. The tests read like the requirements:

* when the battery drops, MoveToGoal is halted and its goal cancelled, and it is sent again
  once the battery is charged;
* the Timeout fires after 30 s (of virtual time: the test takes milliseconds);
* cancelling the request halts the whole tree, at whatever point it is cancelled.

``conftest.py`` beside this file puts every test on virtual time, on asyncio and trio. Run
them with ``pytest examples/testing``.
"""

from __future__ import annotations

import anyio
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import (
    ScriptedCondition,
    ScriptedNodes,
    TransitionRecorder,
    VirtualClock,
    explore_cancellation,
    register_scripted,
    wrap_main,
)

BATTERY_TREE = wrap_main(
    """
    <ReactiveSequence>
      <IsLocalized/>
      <Precondition if="battery_ok" else="RUNNING">
        <Timeout msec="30000">
          <MoveToGoal goal="{goal}" _while="battery_ok" _onHalted="aborted := true"/>
        </Timeout>
      </Precondition>
    </ReactiveSequence>
    """
)


class Navigation:
    """A stand-in for the robot's navigation client: a goal takes ``seconds_per_goal``."""

    def __init__(self, seconds_per_goal: float) -> None:
        self.seconds_per_goal = seconds_per_goal
        self.sent: list[str] = []
        self.reached: list[str] = []
        self.cancelled: list[str] = []

    async def drive_to(self, goal: str) -> None:
        self.sent.append(goal)
        try:
            await anyio.sleep(self.seconds_per_goal)
        except anyio.get_cancelled_exc_class():
            self.cancelled.append(goal)  # a real client would send the cancel request here
            raise
        self.reached.append(goal)


def make_tree(navigation: Navigation, battery_ok: bool = True) -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()

    @factory.action("MoveToGoal", ports=[aiobt.input_port("goal", str)])
    async def move_to_goal(node: aiobt.TreeNode) -> bool:
        await navigation.drive_to(node.get_input("goal"))
        return True

    register_scripted(factory, "IsLocalized", ScriptedCondition, returns=["SUCCESS"])
    tree = factory.create_tree_from_text(BATTERY_TREE)
    tree.root_blackboard().set("goal", "kitchen")
    tree.root_blackboard().set("battery_ok", battery_ok)
    return tree


async def drop_battery_after(tree: aiobt.Tree, seconds: float, recharge: float) -> None:
    """What the battery monitor of the service does: a blackboard write wakes the tree."""
    await anyio.sleep(seconds)
    tree.root_blackboard().set("battery_ok", False)
    await anyio.sleep(recharge)
    tree.root_blackboard().set("battery_ok", True)


async def test_reaches_the_goal_when_the_battery_holds(virtual_clock: VirtualClock) -> None:
    navigation = Navigation(seconds_per_goal=12.0)
    tree = make_tree(navigation)
    assert await tree.run() is NodeStatus.SUCCESS
    assert navigation.reached == ["kitchen"]
    assert virtual_clock.current_time() == pytest.approx(12.0)


async def test_battery_drop_halts_move_to_goal_and_cancels_its_goal(
    virtual_clock: VirtualClock,
) -> None:
    navigation = Navigation(seconds_per_goal=12.0)
    tree = make_tree(navigation)
    recorder = TransitionRecorder(tree, transition_to_idle=False)
    async with anyio.create_task_group() as group:
        group.start_soon(drop_battery_after, tree, 5.0, 3.0)
        status = await tree.run()
    # At 5 s the Precondition sees the low battery: MoveToGoal is halted (its goal
    # cancelled, its _onHalted run) and the tree waits, RUNNING. At 8 s the battery is
    # charged again: MoveToGoal is sent again and reaches the goal 12 s later.
    assert status is NodeStatus.SUCCESS
    assert navigation.cancelled == ["kitchen"]
    assert navigation.sent == ["kitchen", "kitchen"]
    assert navigation.reached == ["kitchen"]
    assert tree.root_blackboard().get("aborted") == 1  # `true` is 1.0 in scripts
    assert virtual_clock.current_time() == pytest.approx(20.0)
    assert recorder.ticks[0][:5] == [
        "ReactiveSequence IDLE->RUNNING",
        "IsLocalized IDLE->SUCCESS",
        "Timeout IDLE->RUNNING",  # Timeout is RUNNING once it has armed its timer,
        "MoveToGoal IDLE->RUNNING",  # then ticks its child;
        "Precondition IDLE->RUNNING",  # a parent's status is set when its tick returns
    ]


async def test_timeout_fires_after_30_seconds(virtual_clock: VirtualClock) -> None:
    navigation = Navigation(seconds_per_goal=3600.0)  # the goal is never reached
    tree = make_tree(navigation)
    assert await tree.run() is NodeStatus.FAILURE
    assert virtual_clock.current_time() == pytest.approx(30.0)
    assert navigation.cancelled == ["kitchen"]


async def test_a_low_battery_at_the_start_waits_for_the_charge(
    virtual_clock: VirtualClock,
) -> None:
    """``else="RUNNING"``: nothing is sent until the battery is charged."""
    navigation = Navigation(seconds_per_goal=12.0)
    tree = make_tree(navigation, battery_ok=False)

    async def charge_after(seconds: float) -> None:
        await anyio.sleep(seconds)
        assert navigation.sent == []
        tree.root_blackboard().set("battery_ok", True)

    async with anyio.create_task_group() as group:
        group.start_soon(charge_after, 40.0)
        assert await tree.run() is NodeStatus.SUCCESS
    assert navigation.reached == ["kitchen"]
    assert virtual_clock.current_time() == pytest.approx(52.0)


async def test_cancelling_the_request_halts_the_whole_tree() -> None:
    navigation = Navigation(seconds_per_goal=12.0)
    tree = make_tree(navigation)
    with anyio.move_on_after(5.0) as request:  # the caller gives up after 5 s
        await tree.run()
    assert request.cancelled_caught
    assert navigation.cancelled == ["kitchen"]
    assert tree.root_blackboard().get("aborted") == 1
    assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())


async def test_cancelling_the_request_at_any_point_loses_nothing() -> None:
    """Cancelled at every tick and every await of MoveToGoal: every RUNNING node is halted
    once, MoveToGoal's goal is cancelled before its ``_onHalted`` runs, no task is left."""
    navigations: list[Navigation] = []
    monitors: dict[aiobt.Tree, float] = {}

    def fresh_tree() -> aiobt.Tree:
        navigation = Navigation(seconds_per_goal=12.0)
        navigations.append(navigation)
        tree = make_tree(navigation)
        monitors[tree] = 5.0
        return tree

    async def request(tree: aiobt.Tree) -> NodeStatus:
        async with anyio.create_task_group() as group:
            group.start_soon(drop_battery_after, tree, monitors.pop(tree), 3.0)
            status = await tree.run()
            group.cancel_scope.cancel()
        return status

    report = await explore_cancellation(fresh_tree, request)
    assert report.reference.outcome == "returned"
    assert report.cancelled >= 2, report
    # Every goal sent was either reached or cancelled: none is left driving.
    assert all(len(nav.sent) == len(nav.cancelled) + len(nav.reached) for nav in navigations)


def test_scripted_condition_counts_its_ticks() -> None:
    """The handle ``register_scripted`` returns finds IsLocalized in the tree built last."""
    factory = aiobt.BehaviorTreeFactory()
    localized: ScriptedNodes[ScriptedCondition] = register_scripted(
        factory, "IsLocalized", ScriptedCondition, returns=["FAILURE"]
    )
    factory.register_simple_action("MoveToGoal", lambda node: True, [aiobt.input_port("goal")])
    tree = factory.create_tree_from_text(BATTERY_TREE)
    assert anyio.run(tree.run) is NodeStatus.FAILURE
    assert localized["IsLocalized"].counters.ticks == 1
