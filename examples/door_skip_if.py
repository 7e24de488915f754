"""If-then-else without a custom condition: ``_skipIf`` versus the old Fallback/Inverter.

Before pre-conditions, "open the door only if it is closed" needed a condition node and a
Fallback around an Inverter::

    <Fallback>
        <Inverter>
            <IsDoorClosed/>
        </Inverter>
        <OpenDoor/>
    </Fallback>

When ``door_closed`` is a blackboard entry, one attribute says the same::

    <OpenDoor _skipIf="!door_closed"/>

``_skipIf`` is evaluated once, when the node starts (it is IDLE): if it is true the node is
not ticked at all and returns SKIPPED, which its parent treats as "nothing happened" (the
node's own status never changes, so the logger prints no line for it).

Run it with ``python examples/door_skip_if.py``: both trees run with ``door_closed`` true,
then false; OpenDoor (a coroutine: the node is RUNNING while it awaits) runs only when the
door is closed.
"""

from __future__ import annotations

import anyio

import aiobt

PREVIOUS_APPROACH = """
<root BTCPP_format="4">
  <BehaviorTree ID="Previous">
    <Sequence>
      <Fallback>
        <Inverter>
          <IsDoorClosed/>
        </Inverter>
        <OpenDoor/>
      </Fallback>
      <PassThroughDoor/>
    </Sequence>
  </BehaviorTree>
</root>
"""

WITH_SKIP_IF = """
<root BTCPP_format="4">
  <BehaviorTree ID="WithSkipIf">
    <Sequence>
      <OpenDoor _skipIf="!door_closed"/>
      <PassThroughDoor/>
    </Sequence>
  </BehaviorTree>
</root>
"""


def make_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()

    @factory.condition("IsDoorClosed")
    def is_door_closed(node: aiobt.TreeNode) -> bool:
        closed: bool = node.config.blackboard.get("door_closed")
        return closed

    @factory.action("OpenDoor")
    async def open_door(node: aiobt.TreeNode) -> bool:
        print("    (opening the door...)")
        await anyio.sleep(0.02)
        node.config.blackboard.set("door_closed", False)
        return True

    @factory.action("PassThroughDoor")
    async def pass_through_door(node: aiobt.TreeNode) -> bool:
        await anyio.sleep(0.01)
        return True

    return factory


async def run_tree(factory: aiobt.BehaviorTreeFactory, xml: str, door_closed: bool) -> None:
    tree: aiobt.Tree = factory.create_tree_from_text(xml)
    tree.root_blackboard().set("door_closed", door_closed)
    with aiobt.StdCoutLogger(tree) as logger:
        logger.transition_to_idle = False  # print starts and results, not the resets
        status = await tree.run()
    print(f"--> {status}, door_closed={tree.root_blackboard().get('door_closed')}\n")


async def main() -> None:
    factory = make_factory()
    for title, xml in (
        ("previous approach: Fallback + Inverter + IsDoorClosed", PREVIOUS_APPROACH),
        ('new approach: <OpenDoor _skipIf="!door_closed"/>', WITH_SKIP_IF),
    ):
        for door_closed in (True, False):
            print(f"== {title}, door_closed={door_closed}")
            await run_tree(factory, xml, door_closed)


if __name__ == "__main__":
    anyio.run(main)
