"""``<Precondition>`` versus ``_successIf`` versus ``_while``: which condition is checked when.

While MoveToGoal runs, a battery monitor (a task next to ``tree.run()``) changes
``battery_ok``: the robot is charging when the tree starts, the battery is charged a moment
later, it runs low when the robot is halfway, and it is charged again a little later. Four
trees see this differently:

1. ``<Precondition if="battery_ok" else="RUNNING"><MoveToGoal/></Precondition>``: the
   condition is checked on every tick (the pre/post-conditions page: "use the <Precondition>
   decorator node ... when you need a condition to be checked on every tick"). While
   ``battery_ok`` is false the decorator returns RUNNING without ticking MoveToGoal: it waits
   for the charge. When the battery runs low halfway, MoveToGoal is halted (its task is
   cancelled, the wheels stop) and the tree stays RUNNING; once charged again, MoveToGoal
   starts over and reaches the goal.
2. ``<MoveToGoal _successIf="battery_ok"/>``, battery low at the start: ``_successIf`` is
   evaluated once, when the node starts. It is false, so MoveToGoal starts at once (it does
   not wait for the charge), and nothing that happens to ``battery_ok`` later matters.
3. The same, battery already charged: ``_successIf`` means "skip the node and return
   SUCCESS", so MoveToGoal does not run at all. It is not a guard.
4. ``<MoveToGoal _while="battery_ok" _onHalted="aborted := true"/>``, battery charged at the
   start: ``_while`` is checked on every tick, also while the node is RUNNING. When the
   battery runs low the node is halted: its task is cancelled, its cleanup runs, then its
   ``_onHalted`` script; the node returns SKIPPED, and so does the tree.

The monitor only writes the blackboard: a write from outside a tick wakes the event-driven
``tree.run()``, which ticks again at once and sees the new value.

Run it with ``python examples/battery_precondition.py``.
"""

from __future__ import annotations

import anyio

import aiobt

TREES = {
    "WithPrecondition": """
        <ReactiveSequence>
          <Precondition if="battery_ok" else="RUNNING">
            <MoveToGoal/>
          </Precondition>
        </ReactiveSequence>
    """,
    "WithSuccessIf": """
        <ReactiveSequence>
          <MoveToGoal _successIf="battery_ok"/>
        </ReactiveSequence>
    """,
    "WithWhile": """
        <ReactiveSequence>
          <MoveToGoal _while="battery_ok" _onHalted="aborted := true"/>
        </ReactiveSequence>
    """,
}

STEPS = 4
STEP_SECONDS = 0.02
CHARGING_SECONDS = 0.03


class Robot:
    """What MoveToGoal and the battery monitor share."""

    def __init__(self) -> None:
        self.halfway = anyio.Event()
        self.moves = 0


def make_factory(robot: Robot) -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()

    @factory.action("MoveToGoal")
    async def move_to_goal(node: aiobt.TreeNode) -> bool:
        robot.moves += 1
        try:
            for step in range(1, STEPS + 1):
                await anyio.sleep(STEP_SECONDS)
                print(f"    MoveToGoal: step {step}/{STEPS}")
                if step == STEPS // 2 and robot.moves == 1:
                    robot.halfway.set()
        except anyio.get_cancelled_exc_class():
            print("    MoveToGoal: cancelled, stopping the wheels")
            raise
        return True

    return factory


async def battery_monitor(tree: aiobt.Tree, robot: Robot) -> None:
    blackboard = tree.root_blackboard()
    if not blackboard.get("battery_ok"):
        await anyio.sleep(CHARGING_SECONDS)
        print("    [monitor] battery charged: battery_ok = true")
        blackboard.set("battery_ok", True)
    await robot.halfway.wait()
    print("    [monitor] battery low: battery_ok = false")
    blackboard.set("battery_ok", False)
    await anyio.sleep(CHARGING_SECONDS)
    print("    [monitor] battery charged again: battery_ok = true")
    blackboard.set("battery_ok", True)


async def run_tree(tree_id: str, battery_ok: bool) -> aiobt.NodeStatus:
    robot = Robot()
    factory = make_factory(robot)
    xml = f"""
      <root BTCPP_format="4">
        <BehaviorTree ID="{tree_id}">{TREES[tree_id]}</BehaviorTree>
      </root>
    """
    tree: aiobt.Tree = factory.create_tree_from_text(xml)
    blackboard = tree.root_blackboard()
    blackboard.set("battery_ok", battery_ok)
    with aiobt.StdCoutLogger(tree):
        async with anyio.create_task_group() as group:
            group.start_soon(battery_monitor, tree, robot)
            status = await tree.run()
            group.cancel_scope.cancel()  # the monitor may still be waiting for "halfway"
    aborted = "aborted" in blackboard and bool(blackboard.get("aborted"))
    print(f"--> {status}, aborted={aborted}\n")
    return status


async def main() -> None:
    print('== 1. <Precondition if="battery_ok" else="RUNNING">, battery low at the start')
    await run_tree("WithPrecondition", battery_ok=False)
    print('== 2. <MoveToGoal _successIf="battery_ok"/>, battery low at the start')
    await run_tree("WithSuccessIf", battery_ok=False)
    print('== 3. <MoveToGoal _successIf="battery_ok"/>, battery charged at the start')
    await run_tree("WithSuccessIf", battery_ok=True)
    print('== 4. <MoveToGoal _while="battery_ok"/>, battery charged at the start')
    await run_tree("WithWhile", battery_ok=True)


if __name__ == "__main__":
    anyio.run(main)
