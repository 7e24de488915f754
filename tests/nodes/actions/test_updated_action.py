"""WasEntryUpdated: SUCCESS when the entry's sequence id changed since the node last looked,
FAILURE otherwise (missing entry included)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import Blackboard, NodeStatus
from aiobt.nodes.actions import EntryUpdatedAction

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = pytest.mark.anyio


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def make_tree(body: str, bb: Blackboard | None = None) -> aiobt.Tree:
    tree: aiobt.Tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(body), bb)
    return tree


async def ticks(tree: aiobt.Tree, count: int) -> list[NodeStatus]:
    async with tree:
        return [await tree.tick_exactly_once() for _ in range(count)]


@pytest.mark.parametrize("entry", ["{a}", "a", " {a} "])
async def test_entry_written_before_counts_once(entry: str) -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    tree = make_tree(f'<WasEntryUpdated entry="{entry}"/>', bb)
    assert await ticks(tree, 3) == [SUCCESS, FAILURE, FAILURE]


async def test_each_write_is_seen_once() -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    tree = make_tree('<WasEntryUpdated entry="{a}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("a", 1)  # the same value: still a write
        assert await tree.tick_exactly_once() is SUCCESS
        assert await tree.tick_exactly_once() is FAILURE
        bb.set("a", 2)
        bb.set("a", 3)
        assert await tree.tick_exactly_once() is SUCCESS
        assert await tree.tick_exactly_once() is FAILURE


async def test_entry_written_by_a_script_on_every_tick_is_always_updated() -> None:
    tree = make_tree('<Sequence><Script code="a := 1"/><WasEntryUpdated entry="a"/></Sequence>')
    assert await ticks(tree, 3) == [SUCCESS] * 3


async def test_declared_but_never_written_entry_is_not_updated() -> None:
    """``entry="{a}"`` creates ``a``, empty, when the tree is built."""
    tree = make_tree('<WasEntryUpdated entry="{a}"/>')
    assert await ticks(tree, 2) == [FAILURE, FAILURE]
    assert tree.root_blackboard().get_keys() == ["a"]


async def test_missing_entry_is_not_updated() -> None:
    tree = make_tree('<WasEntryUpdated entry="a"/>')
    assert await ticks(tree, 2) == [FAILURE, FAILURE]
    assert tree.root_blackboard().get_keys() == []


async def test_two_nodes_watching_one_entry_keep_their_own_memory() -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    tree = make_tree(
        '<Sequence><WasEntryUpdated name="first" entry="a"/>'
        '<Inverter><WasEntryUpdated name="second" entry="a"/></Inverter></Sequence>',
        bb,
    )
    # `first` sees the write: SUCCESS; `second` sees it as well: SUCCESS, inverted: FAILURE.
    assert await ticks(tree, 1) == [FAILURE]


@pytest.mark.parametrize("body", ["<WasEntryUpdated/>", '<WasEntryUpdated entry=""/>'])
def test_missing_entry_port_is_a_load_error(body: str) -> None:
    with pytest.raises(aiobt.LogicError, match="Missing port 'entry' in WasEntryUpdated"):
        make_tree(body)


async def test_halt_keeps_the_last_sequence_id_seen() -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    tree = make_tree('<WasEntryUpdated entry="a"/>', bb)
    node = tree.root_node
    assert isinstance(node, EntryUpdatedAction)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        node.set_status(SUCCESS)
        node.halt_node()
        assert node.status is NodeStatus.IDLE
        assert await tree.tick_exactly_once() is FAILURE
