"""TestNode (BT.CPP actions/test_node.cpp): return_status, return_status_script, async_delay
on the tree's timers (virtual time here), the success/failure/post scripts, halt."""

from __future__ import annotations

import dataclasses

import pytest

import aiobt
from aiobt import NodeExecutionError, NodeStatus
from aiobt.testing import TestNode, TestNodeConfig, current_virtual_clock, wrap_main
from aiobt.testing.pytest_plugin import virtual_anyio_backend

pytestmark = pytest.mark.anyio
anyio_backend = virtual_anyio_backend()

SUCCESS, FAILURE, RUNNING = NodeStatus.SUCCESS, NodeStatus.FAILURE, NodeStatus.RUNNING


def _tree(config: TestNodeConfig, body: str = "<Act/>", **entries: object) -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", lambda node: True)
    factory.add_substitution_rule("Act", config)
    tree = factory.create_tree_from_text(wrap_main(body))
    for key, value in entries.items():
        tree.root_blackboard().set(key, value)
    return tree


def _scripted(config: TestNodeConfig) -> TestNodeConfig:
    return dataclasses.replace(
        config, success_script="s := 1", failure_script="f := 1", post_script="p := s + f"
    )


@pytest.mark.parametrize(("status", "s", "f"), [(SUCCESS, 1, 0), (FAILURE, 0, 1)])
async def test_return_status_and_scripts(status: NodeStatus, s: int, f: int) -> None:
    tree = _tree(_scripted(TestNodeConfig(return_status=status)), s=0, f=0)
    async with tree:
        assert await tree.tick_exactly_once() is status
    bb = tree.root_blackboard()
    assert (bb.get("s"), bb.get("f"), bb.get("p")) == (s, f, s + f)


async def test_return_status_script_names_statuses_and_wins() -> None:
    config = _scripted(
        TestNodeConfig(return_status=SUCCESS, return_status_script="n > 1 ? FAILURE : SUCCESS")
    )
    tree = _tree(config, n=2, s=0, f=0)
    assert await tree.tick_while_running() is FAILURE
    assert tree.root_blackboard().get("f") == 1
    tree.root_blackboard().set("n", 0)
    assert await tree.tick_while_running() is SUCCESS


async def test_return_status_script_may_give_a_name() -> None:
    assert (
        await _tree(TestNodeConfig(return_status_script="'FAILURE'")).tick_while_running()
        is FAILURE
    )


@pytest.mark.parametrize(
    ("script", "message"),
    [
        ("IDLE", "TestNode return_status_script resolved to invalid status (<NodeStatus.IDLE: 0>)"),
        (
            "'nope'",
            "TestNode 'Act::1': return_status_script must give a status (RUNNING, "
            "SUCCESS, FAILURE, SKIPPED), not 'nope'",
        ),
        (
            "2.5",
            "TestNode 'Act::1': return_status_script must give a status (RUNNING, "
            "SUCCESS, FAILURE, SKIPPED), not 2.5",
        ),
    ],
)
async def test_return_status_script_errors(script: str, message: str) -> None:
    tree = _tree(TestNodeConfig(return_status_script=script))
    with pytest.raises(NodeExecutionError) as error:
        await tree.tick_while_running()
    assert error.value.original_message == message


async def test_complete_func_wins() -> None:
    calls: list[str] = []

    def complete() -> NodeStatus:
        calls.append("called")
        return FAILURE

    tree = _tree(TestNodeConfig(return_status_script="SUCCESS", complete_func=complete))
    assert await tree.tick_while_running() is FAILURE
    assert calls == ["called"]


async def test_async_delay_runs_on_the_tree_timers() -> None:
    tree = _tree(TestNodeConfig(return_status=SUCCESS, async_delay=2000, post_script="p := 1"))
    clock = current_virtual_clock()
    assert clock is not None
    start = clock.current_time()
    async with tree:
        assert await tree.tick_once() is RUNNING
        assert await tree.tick_while_running(sleep=None) is SUCCESS
    assert clock.current_time() - start == pytest.approx(2.0)
    assert tree.root_blackboard().get("p") == 1


async def test_halt_cancels_the_delay_and_the_scripts() -> None:
    tree = _tree(
        TestNodeConfig(return_status=SUCCESS, async_delay=1000, post_script="p := 1"),
        '<Timeout msec="500"><Act/></Timeout>',
    )
    assert await tree.tick_while_running(sleep=None) is FAILURE
    assert "p" not in tree.root_blackboard()
    node = tree.subtrees[0].nodes[1]
    assert isinstance(node, TestNode) and node._timer is None


async def test_running_forever_without_delay() -> None:
    tree = _tree(TestNodeConfig(return_status=RUNNING))
    async with tree:
        for _ in range(3):
            assert await tree.tick_once() is RUNNING
