"""Design pattern: error codes. Branch on *why* an action failed, not only on whether it did.

A node returns SUCCESS or FAILURE, which is too little when each kind of failure needs its
own recovery. Here MoveBase writes an error code to an output port ``return``; the code is
an ``IntEnum`` registered with ``register_scripting_enums``, so the scripts read its names::

    <Sequence>
        <ForceSuccess>
            <MoveBase goal="{target}" return="{error_code}"/>
        </ForceSuccess>
        <ClearPath    _skipIf="error_code != BLOCKED"/>
        <RequestHelp  _skipIf="error_code != UNREACHABLE"/>
        <ReturnToDock _successIf="error_code == OK"/>
    </Sequence>

``ForceSuccess`` lets the Sequence go on after a failed MoveBase, then every branch decides
for itself whether it applies: ``_skipIf`` skips a branch (SKIPPED: the Sequence moves on),
``_successIf`` skips a node *and counts it as SUCCESS*: the robot goes back to its dock
unless it arrived. Both are evaluated once, when the node starts.

Run it with ``python examples/error_codes.py``: the tree runs for a target that is reached
(OK), one behind an obstacle (BLOCKED) and one that no path leads to (UNREACHABLE).
"""

from __future__ import annotations

import enum

import anyio

import aiobt

XML = """
<root BTCPP_format="4">
  <BehaviorTree ID="ErrorCodes">
    <Sequence>
      <ForceSuccess>
        <MoveBase goal="{target}" return="{error_code}"/>
      </ForceSuccess>
      <ClearPath    _skipIf="error_code != BLOCKED"/>
      <RequestHelp  _skipIf="error_code != UNREACHABLE"/>
      <ReturnToDock _successIf="error_code == OK"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


class MoveBaseError(enum.IntEnum):
    """Why MoveBase stopped."""

    OK = 0
    BLOCKED = 1
    UNREACHABLE = 2


#: The outcome of driving to each target of this example.
OUTCOMES = {
    "kitchen": MoveBaseError.OK,
    "corridor": MoveBaseError.BLOCKED,
    "roof": MoveBaseError.UNREACHABLE,
}


def make_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_scripting_enums(MoveBaseError)

    @factory.action(
        "MoveBase",
        ports=[aiobt.input_port("goal", str), aiobt.output_port("return", MoveBaseError)],
    )
    async def move_base(node: aiobt.TreeNode) -> bool:
        goal: str = node.get_input("goal")
        await anyio.sleep(0.02)  # driving
        error = OUTCOMES[goal]
        node.set_output("return", error)
        return error is MoveBaseError.OK

    async def recovery(node: aiobt.TreeNode) -> bool:
        print(f"    ({node.name}...)")
        await anyio.sleep(0.01)
        return True

    for name in ("ClearPath", "RequestHelp", "ReturnToDock"):
        factory.register_simple_action(name, recovery)
    return factory


async def main() -> None:
    factory = make_factory()
    for target in OUTCOMES:
        print(f"== target={target}")
        tree: aiobt.Tree = factory.create_tree_from_text(XML)
        blackboard = tree.root_blackboard()
        blackboard.set("target", target)
        with aiobt.StdCoutLogger(tree) as logger:
            logger.transition_to_idle = False  # print starts and results, not the resets
            status = await tree.run()
        error_code = MoveBaseError(blackboard.get("error_code"))
        print(f"--> {status}, error_code={error_code.name}\n")


if __name__ == "__main__":
    anyio.run(main)
