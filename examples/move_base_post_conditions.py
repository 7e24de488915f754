"""Post-conditions: write a result to the blackboard from ``_onSuccess``/``_onFailure``.

In BT.CPP 3.x, storing "did MoveBase work?" in the blackboard took five nodes::

    <Fallback>
        <Sequence>
            <MoveBase goal="{target}"/>
            <SetBlackboard output_key="result" value="0"/>
        </Sequence>
        <ForceFailure>
            <SetBlackboard output_key="result" value="-1"/>
        </ForceFailure>
    </Fallback>

With post-conditions it is one node, and the scripts can use enums registered with the
factory (``register_scripting_enums``), so the result is ``OK``/``ERROR``, not magic
numbers::

    <MoveBase goal="{target}" _onSuccess="result:=OK" _onFailure="result:=ERROR"/>

``_onSuccess`` runs when the node returns SUCCESS, ``_onFailure`` when it returns FAILURE;
neither runs while it is RUNNING. Note the types: SetBlackboard writes the text of its
``value`` (``'0'``, ``'-1'``); in a script an enum name is a number, a float as in BT.CPP
(where it is a double), so ``result`` holds ``0.0`` or ``-1.0``.

Run it with ``python examples/move_base_post_conditions.py``: both trees drive to a reachable
goal (``kitchen``) and to an unreachable one (``moon``).
"""

from __future__ import annotations

import enum

import anyio

import aiobt

PREVIOUS_VERSION = """
<root BTCPP_format="4">
  <BehaviorTree ID="Previous">
    <Fallback>
      <Sequence>
        <MoveBase goal="{target}"/>
        <SetBlackboard output_key="result" value="0"/>
      </Sequence>
      <ForceFailure>
        <SetBlackboard output_key="result" value="-1"/>
      </ForceFailure>
    </Fallback>
  </BehaviorTree>
</root>
"""

NEW_IMPLEMENTATION = """
<root BTCPP_format="4">
  <BehaviorTree ID="New">
    <MoveBase goal="{target}" _onSuccess="result:=OK" _onFailure="result:=ERROR"/>
  </BehaviorTree>
</root>
"""


class MoveResult(enum.IntEnum):
    """What the tree stores in ``result``; the same numbers as the old version."""

    OK = 0
    ERROR = -1


#: Where MoveBase can drive to.
REACHABLE = frozenset({"kitchen", "charging_station"})


def make_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_scripting_enums(MoveResult)

    @factory.action("MoveBase", ports=[aiobt.input_port("goal", str)])
    async def move_base(node: aiobt.TreeNode) -> bool:
        goal: str = node.get_input("goal")
        await anyio.sleep(0.02)  # driving
        return goal in REACHABLE

    return factory


async def run_tree(factory: aiobt.BehaviorTreeFactory, xml: str, target: str) -> float:
    tree: aiobt.Tree = factory.create_tree_from_text(xml)
    blackboard = tree.root_blackboard()
    blackboard.set("target", target)
    with aiobt.StdCoutLogger(tree) as logger:
        logger.transition_to_idle = False  # print starts and results, not the resets
        status = await tree.run()
    result: float = blackboard.get("result")
    print(f"--> {status}, result={result!r}")
    return result


async def main() -> None:
    factory = make_factory()
    for target in ("kitchen", "moon"):
        print(f"== previous version (Fallback, SetBlackboard), target={target}")
        await run_tree(factory, PREVIOUS_VERSION, target)
        print()
        print(f"== new implementation (_onSuccess/_onFailure), target={target}")
        result = await run_tree(factory, NEW_IMPLEMENTATION, target)
        # An enum name evaluates to a float in scripts (as in BT.CPP, where it is a double),
        # so `result` holds 0.0 or -1.0: make it an int, then the enum.
        print(f"    as the enum: {MoveResult(int(result))!r}\n")


if __name__ == "__main__":
    anyio.run(main)
