"""Nodes for the tool tests: ``--nodes tests/data/tools/robot_nodes.py:register``.

``Wait`` sleeps ``seconds``; ``WaitFile`` waits (polling, at most 30 s) until the file
``path`` exists, so a test decides when it ends; ``Boom`` raises.
"""

from __future__ import annotations

import anyio

from aiobt import BehaviorTreeFactory, TreeNode, input_port, output_port


async def _wait(node: TreeNode) -> None:
    await anyio.sleep(float(node.get_input("seconds")))


async def _wait_file(node: TreeNode) -> None:
    path = anyio.Path(str(node.get_input("path")))
    with anyio.fail_after(30):
        while not await path.exists():  # noqa: ASYNC110 - another process creates the file
            await anyio.sleep(0.02)


def _boom(node: TreeNode) -> None:
    raise RuntimeError("the motor caught fire")


def _measure(node: TreeNode) -> None:
    node.set_output("distance", 4.5)


def register(factory: BehaviorTreeFactory) -> None:
    factory.register_simple_action("Wait", _wait, [input_port("seconds", float)])
    factory.register_simple_action("WaitFile", _wait_file, [input_port("path", str)])
    factory.register_simple_action("Boom", _boom)
    factory.register_simple_action("Measure", _measure, [output_port("distance", float)])


def broken(factory: BehaviorTreeFactory) -> None:
    factory.register_simple_action("Wait", _wait)
    factory.register_simple_action("Wait", _wait)
