"""Design pattern: states and declarative trees. Each node says *when* it applies.

A state stored in the blackboard (an ``IntEnum`` registered with
``register_scripting_enums``, so scripts compare names, not numbers) decides which nodes
run, and post-conditions move the state on::

    <Land _skipIf="state != DO_LANDING" _onSuccess="state = LANDED"/>

Land is executed only when ``state`` is DO_LANDING; the coroutine lowers ``altitude`` on the
blackboard and, once it is small enough, succeeds, so ``state`` becomes LANDED. Because
every node carries its own guard, the tree is declarative: the order of the nodes does not
decide what is safe to do. The second tree below has the same three nodes in the reverse
order, ticked three times by a Repeat: it flies the same mission, one step per pass.

``_skipIf`` is evaluated when the node starts; a node that must also stop when the state
changes *while* it runs needs ``_while`` (see battery_precondition.py).

Run it with ``python examples/landing_states.py``.
"""

from __future__ import annotations

import enum

import anyio

import aiobt

MISSION = """
<root BTCPP_format="4">
  <BehaviorTree ID="Mission">
    <Sequence>
      <Cruise     _skipIf="state != FLYING"     _onSuccess="state = DO_LANDING"/>
      <Land       _skipIf="state != DO_LANDING" _onSuccess="state = LANDED"/>
      <StopMotors _skipIf="state != LANDED"/>
    </Sequence>
  </BehaviorTree>
</root>
"""

REORDERED_MISSION = """
<root BTCPP_format="4">
  <BehaviorTree ID="ReorderedMission">
    <Repeat num_cycles="3">
      <Sequence>
        <StopMotors _skipIf="state != LANDED"/>
        <Land       _skipIf="state != DO_LANDING" _onSuccess="state = LANDED"/>
        <Cruise     _skipIf="state != FLYING"     _onSuccess="state = DO_LANDING"/>
      </Sequence>
    </Repeat>
  </BehaviorTree>
</root>
"""


class FlightState(enum.IntEnum):
    FLYING = 1
    DO_LANDING = 2
    LANDED = 3


#: Metres lost per step of Land, and the altitude at which the drone has touched down.
DESCENT_STEP = 2.5
TOUCHDOWN = 0.5


def make_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_scripting_enums(FlightState)

    @factory.action("Cruise")
    async def cruise(node: aiobt.TreeNode) -> bool:
        await anyio.sleep(0.01)
        return True

    @factory.action("Land")
    async def land(node: aiobt.TreeNode) -> bool:
        blackboard = node.config.blackboard
        altitude: float = blackboard.get("altitude")
        while altitude > TOUCHDOWN:
            await anyio.sleep(0.01)
            altitude = max(altitude - DESCENT_STEP, 0.0)
            blackboard.set("altitude", altitude)
            print(f"    altitude {altitude:4.1f} m")
        return True

    @factory.action("StopMotors")
    async def stop_motors(node: aiobt.TreeNode) -> bool:
        await anyio.sleep(0.01)
        return True

    return factory


async def fly(
    factory: aiobt.BehaviorTreeFactory, xml: str, state: FlightState, altitude: float
) -> None:
    tree: aiobt.Tree = factory.create_tree_from_text(xml)
    blackboard = tree.root_blackboard()
    blackboard.set("state", state)
    blackboard.set("altitude", altitude)
    with aiobt.StdCoutLogger(tree) as logger:
        logger.transition_to_idle = False  # print starts and results, not the resets
        status = await tree.run()
    final = FlightState(blackboard.get("state"))
    print(f"--> {status}, state={final.name}, altitude={blackboard.get('altitude')}\n")


async def main() -> None:
    factory = make_factory()
    for state, altitude in (
        (FlightState.FLYING, 10.0),
        (FlightState.DO_LANDING, 5.0),
        (FlightState.LANDED, 0.0),
    ):
        print(f"== mission, starting with state={state.name}, altitude={altitude}")
        await fly(factory, MISSION, state, altitude)
    print("== the same nodes in the reverse order, three passes, from state=FLYING")
    await fly(factory, REORDERED_MISSION, FlightState.FLYING, 10.0)


if __name__ == "__main__":
    anyio.run(main)
