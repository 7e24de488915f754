"""aiobt in one screen: a BehaviorTree.CPP 4 tree whose actions are coroutines.

The tree opens the door only if it is closed (a pre-condition), then drives to the target
and records the outcome in the blackboard (post-conditions, with enums)::

    <Sequence>
        <OpenDoor _skipIf="!door_closed"/>
        <MoveBase goal="{target}" _onSuccess="result := OK" _onFailure="result := ERROR"/>
    </Sequence>

OpenDoor and MoveBase are ``async def`` functions: while one awaits, its node is RUNNING,
and ``tree.run()`` sleeps until the task finishes. This is what ``make demo`` runs; the
other files of ``examples/`` take each idea further (see examples/README.md).
"""

from __future__ import annotations

import enum

import anyio

import aiobt

XML = """
<root BTCPP_format="4">
  <BehaviorTree ID="Demo">
    <Sequence>
      <OpenDoor _skipIf="!door_closed"/>
      <MoveBase goal="{target}" _onSuccess="result := OK" _onFailure="result := ERROR"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


class MoveResult(enum.IntEnum):
    OK = 0
    ERROR = 1


factory = aiobt.BehaviorTreeFactory()
factory.register_scripting_enums(MoveResult)


@factory.action("OpenDoor")
async def open_door(node: aiobt.TreeNode) -> bool:
    print("    OpenDoor: opening...")
    await anyio.sleep(0.02)  # the node is RUNNING meanwhile
    node.config.blackboard.set("door_closed", False)
    return True


@factory.action("MoveBase", ports=[aiobt.input_port("goal", str)])
async def move_base(node: aiobt.TreeNode) -> bool:
    goal: str = node.get_input("goal")
    print(f"    MoveBase: driving to {goal}...")
    await anyio.sleep(0.03)
    return goal != "moon"  # everything is reachable, except the moon


async def mission(door_closed: bool, target: str) -> None:
    print(f"== door_closed={door_closed}, target={target}")
    tree: aiobt.Tree = factory.create_tree_from_text(XML)
    blackboard = tree.root_blackboard()
    blackboard.set("door_closed", door_closed)
    blackboard.set("target", target)
    with aiobt.StdCoutLogger(tree) as logger:
        logger.transition_to_idle = False  # print starts and results, not the resets
        status = await tree.run()
    print(f"--> {status}")
    for key in sorted(blackboard.get_keys()):
        value = blackboard.get(key)
        # Enum names are numbers in scripts, floats as in BT.CPP: `result` holds 0.0 or 1.0.
        note = f"  ({MoveResult(int(value)).name})" if key == "result" else ""
        print(f"    {key:<12} = {value!r}{note}")
    print()


async def main() -> None:
    await mission(door_closed=True, target="kitchen")
    await mission(door_closed=False, target="moon")


if __name__ == "__main__":
    anyio.run(main)
