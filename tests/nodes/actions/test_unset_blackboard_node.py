"""UnsetBlackboard: removes an entry of the node's own blackboard; SUCCESS either way."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import Blackboard, NodeExecutionError, NodeStatus

SUCCESS = NodeStatus.SUCCESS


# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = pytest.mark.anyio


def wrap(body: str, *subtrees: str) -> str:
    return (
        f'<root BTCPP_format="4" main_tree_to_execute="Main">'
        f'<BehaviorTree ID="Main">{body}</BehaviorTree>{"".join(subtrees)}</root>'
    )


def make_tree(body: str, bb: Blackboard | None = None, *subtrees: str) -> aiobt.Tree:
    tree: aiobt.Tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(body, *subtrees), bb)
    return tree


async def tick(tree: aiobt.Tree) -> NodeStatus:
    async with tree:
        return await tree.tick_exactly_once()


async def tick_error(tree: aiobt.Tree, match: str | None = None) -> NodeExecutionError:
    """The error of one tick, caught inside the tree's scope (which would group it)."""
    async with tree:
        with pytest.raises(NodeExecutionError, match=match) as info:
            await tree.tick_exactly_once()
    return info.value


async def test_unset_removes_an_existing_entry() -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    bb.set("b", 2)
    tree = make_tree('<UnsetBlackboard key="a"/>', bb)
    assert await tick(tree) is SUCCESS
    assert bb.get_keys() == ["b"]


async def test_unset_of_a_missing_key_succeeds() -> None:
    tree = make_tree('<UnsetBlackboard key="ghost"/>')
    assert await tick(tree) is SUCCESS
    assert tree.root_blackboard().get_keys() == []


async def test_scripts_no_longer_see_an_unset_entry() -> None:
    tree = make_tree(
        '<Sequence><Script code="a := 1"/><UnsetBlackboard key="a"/>'
        '<Script code="b := a"/></Sequence>'
    )
    await tick_error(tree, "Variable not found: a")
    assert tree.root_blackboard().get_entry("a") is None


async def test_unset_key_from_blackboard_names_the_entry() -> None:
    bb = Blackboard.create()
    bb.set("k", "a")
    bb.set("a", 1)
    tree = make_tree('<UnsetBlackboard key="{k}"/>', bb)
    assert await tick(tree) is SUCCESS
    assert bb.get_keys() == ["k"]


@pytest.mark.parametrize(
    "attributes", ['a="{a}"', '_autoremap="true"'], ids=["remapped", "autoremap"]
)
async def test_unset_inside_a_subtree_leaves_the_parent_entry(attributes: str) -> None:
    """Only the local storage is touched, as Blackboard.unset() does (no remapping)."""
    bb = Blackboard.create()
    bb.set("a", 1)
    tree = make_tree(
        f'<SubTree ID="Sub" {attributes}/>',
        bb,
        '<BehaviorTree ID="Sub"><UnsetBlackboard key="a"/></BehaviorTree>',
    )
    assert await tick(tree) is SUCCESS
    assert bb.get("a") == 1


async def test_unset_inside_a_subtree_removes_its_local_entry() -> None:
    tree = make_tree(
        '<SubTree ID="Sub"/>',
        None,
        '<BehaviorTree ID="Sub"><Sequence><Script code="a := 1"/>'
        '<UnsetBlackboard key="a"/><Script code="b := a"/></Sequence></BehaviorTree>',
    )
    await tick_error(tree, "Variable not found: a")


async def test_unset_key_from_a_missing_entry_fails_the_tick() -> None:
    tree = make_tree('<UnsetBlackboard key="{k}"/>')
    await tick_error(tree, r"missing input port \[key\]")


async def test_unset_halt_resets_status_only() -> None:
    bb = Blackboard.create()
    tree = make_tree('<UnsetBlackboard key="a"/>', bb)
    node = tree.root_node
    async with tree:
        bb.set("a", 1)
        assert await tree.tick_exactly_once() is SUCCESS
        node.set_status(SUCCESS)
        node.halt_node()
        assert node.status is NodeStatus.IDLE
        bb.set("a", 1)
        assert await tree.tick_exactly_once() is SUCCESS
    assert bb.get_entry("a") is None
