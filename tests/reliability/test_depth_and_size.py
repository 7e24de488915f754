"""Deep and large inputs: each either runs or is refused at load time with a clear limit,
never with a ``RecursionError``.

Every test starts from Python's default recursion limit (1,000 frames), so a tree that runs
does so because the runtime provides for it (the builder raises the limit for deep trees),
not because an earlier test left the limit high.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator

import anyio
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.script import parse_script
from aiobt.script.parser import MAX_NESTING
from aiobt.xml.builder import MAX_TREE_DEPTH
from aiobt.xml.reader import ReaderLimits

from ._support import TaskSnapshot, wrap

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


@pytest.fixture(autouse=True)
def default_recursion_limit() -> Iterator[None]:
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(1000)
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def chain(depth: int, leaf: str = "<AlwaysSuccess/>", decorator: str = "Inverter") -> str:
    """``depth`` nested decorators around ``leaf``."""
    return f"<{decorator}>" * depth + leaf + f"</{decorator}>" * depth


def subtree_chain(levels: int, leaf: str, per_tree: int = 500) -> str:
    """A tree ``levels`` deep (SubTree nodes counted), split into trees of at most
    ``per_tree`` levels each linked by a SubTree: no XML document is deeper than the
    reader's limit."""
    trees: list[str] = []
    remaining = levels
    index = 0
    while True:
        if remaining <= per_tree:
            body = chain(remaining - 1, leaf)
            trees.append(f'<BehaviorTree ID="T{index}">{body}</BehaviorTree>')
            break
        # per_tree - 1 decorators, then the SubTree node: per_tree levels
        body = chain(per_tree - 1, f'<SubTree ID="T{index + 1}"/>')
        trees.append(f'<BehaviorTree ID="T{index}">{body}</BehaviorTree>')
        remaining -= per_tree
        index += 1
    return f'<root BTCPP_format="4" main_tree_to_execute="T0">{"".join(trees)}</root>'


def depth_of(tree: aiobt.Tree) -> int:
    deepest = 0
    stack = [(tree.root_node, 1)]
    while stack:
        node, level = stack.pop()
        deepest = max(deepest, level)
        stack.extend((child, level + 1) for child in node.iter_children())
    return deepest


# --------------------------------------------------------------------------------------------
# Deep trees


@pytest.mark.parametrize("limits", [None, ReaderLimits(max_depth=5000)], ids=["default", "5000"])
def test_5000_nested_decorators_in_one_document_are_refused_at_load_time(
    limits: ReaderLimits | None,
) -> None:
    """The reader's depth limit (1,000 by default) or the XML parser's own (2,048 nested
    elements) refuses the document before anything is built."""
    factory = aiobt.BehaviorTreeFactory(reader_limits=limits)
    with pytest.raises(aiobt.XMLError, match="Maximum XML nesting depth exceeded") as info:
        factory.create_tree_from_text(wrap(chain(5000)))
    assert "limit: " in str(info.value)
    assert not isinstance(info.value.__cause__, RecursionError)


def test_1000_nested_decorators_exceed_the_default_reader_limit() -> None:
    with pytest.raises(aiobt.XMLError, match=r"nesting depth exceeded \(limit: 1000\)"):
        aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(chain(1000)))


async def test_900_nested_decorators_tick() -> None:
    """900 Inverters (an even number) around AlwaysSuccess: SUCCESS; around a Sleep:
    RUNNING, then halted by the scope's exit with its ``_onHalted`` run."""
    factory = aiobt.BehaviorTreeFactory()
    tree = factory.create_tree_from_text(wrap(chain(900), "Deep"))
    assert depth_of(tree) == 901
    async with tree:
        assert await tree.tick_once() is SUCCESS
        assert await tree.tick_once() is SUCCESS
    tree = factory.create_tree_from_text(
        wrap(chain(900, '<Sleep msec="60000" _onHalted="halted := 1"/>'), "DeepSleep")
    )
    snapshot = TaskSnapshot()
    async with tree:
        assert await tree.tick_once() is RUNNING
    await snapshot.assert_none_left()
    assert tree.root_blackboard().get("halted") == 1
    assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())


async def test_5000_levels_through_subtrees_tick_and_halt() -> None:
    """The deepest tree the builder accepts (``MAX_TREE_DEPTH`` = 5,000 levels, SubTrees
    included) ticks, and halts from its deepest node up, without a RecursionError."""
    assert MAX_TREE_DEPTH == 5000
    factory = aiobt.BehaviorTreeFactory()
    tree = factory.create_tree_from_text(subtree_chain(5000, "<AlwaysSuccess/>"))
    assert depth_of(tree) == 5000
    async with tree:
        # 4,990 Inverters (the 10 SubTree nodes pass the result through): SUCCESS.
        assert await tree.tick_once() is SUCCESS

    factory = aiobt.BehaviorTreeFactory()
    tree = factory.create_tree_from_text(
        subtree_chain(5000, '<Sleep msec="60000" _onHalted="halted := 1"/>')
    )
    snapshot = TaskSnapshot()
    async with tree:
        assert await tree.tick_once() is RUNNING
        await tree.halt_tree()
        assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())
        assert await tree.tick_once() is RUNNING
    await snapshot.assert_none_left()
    assert tree.subtrees[-1].blackboard.get("halted") == 1


def test_5001_levels_through_subtrees_are_refused_at_creation() -> None:
    with pytest.raises(aiobt.LogicError, match=r"5001 levels deep.*at most 5000 levels"):
        aiobt.BehaviorTreeFactory().create_tree_from_text(subtree_chain(5001, "<AlwaysSuccess/>"))


# --------------------------------------------------------------------------------------------
# Wide trees


async def tick_once_in_scope(tree: aiobt.Tree) -> NodeStatus:
    async with tree:
        return await tree.tick_once()


def test_sequence_of_100000_children_loads_and_ticks() -> None:
    """Loaded once (the slow part), then ticked on each backend: each child once per tick."""
    xml = wrap("<Sequence>" + '<Script code="n += 1"/>' * 100_000 + "</Sequence>")
    bb = aiobt.Blackboard.create()
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml, bb)
    for backend in ("asyncio", "trio"):
        bb.set("n", 0)
        assert anyio.run(tick_once_in_scope, tree, backend=backend) is SUCCESS
        assert bb.get("n") == 100_000


async def test_parallel_of_2000_sleeping_children_halts_them_all() -> None:
    xml = wrap('<Parallel success_count="1">' + '<Sleep msec="60000"/>' * 2_000 + "</Parallel>")
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    snapshot = TaskSnapshot()
    async with tree:
        assert await tree.tick_once() is RUNNING
    await snapshot.assert_none_left()
    assert all(node.status is NodeStatus.IDLE for node in tree.iter_nodes())


# --------------------------------------------------------------------------------------------
# Deep and large scripts


@pytest.mark.parametrize(
    "source",
    [
        "(" * 10_000 + "1" + ")" * 10_000,
        "-" * 10_000 + "1",
        "!" * 10_000 + "true",
        "~" * 10_000 + "1",
        "a := " * 10_000 + "1",
        "true ? " * 10_000 + "1" + " : 2" * 10_000,
        "1" + " + (1" * 10_000 + ")" * 10_000,
    ],
    ids=["parentheses", "minus", "not", "complement", "assignments", "ternaries", "operands"],
)
def test_script_nested_10000_deep_is_refused_with_a_clear_limit(source: str) -> None:
    with pytest.raises(aiobt.ScriptSyntaxError, match="too deeply nested") as info:
        parse_script(source)
    assert f"more than {MAX_NESTING} levels" in str(info.value)
    # Refused where the level past the limit opens (at most 7 characters a level here), not
    # after reading the 10,000 levels.
    assert info.value.pos < 7 * (MAX_NESTING + 1)


def test_script_nested_to_the_limit_runs() -> None:
    depth = MAX_NESTING - 1
    assert parse_script("(" * depth + "1" + ")" * depth)(aiobt.Blackboard.create()) == 1


def test_deep_script_in_xml_is_refused_at_load_time() -> None:
    source = "(" * 10_000 + "1" + ")" * 10_000
    with pytest.raises(aiobt.ScriptSyntaxError, match="too deeply nested") as info:
        aiobt.BehaviorTreeFactory().create_tree_from_text(
            wrap(f'<AlwaysSuccess name="deep" _skipIf="{source}"/>')
        )
    assert info.value.where is not None and "deep" in info.value.where


_100_KB = 100_000


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("n := 0; " + "n += 1; " * (_100_KB // 8), _100_KB // 8),
        ("1" + " + 1" * (_100_KB // 4), _100_KB // 4 + 1),
        ("1" + " <= 1" * (_100_KB // 5), 1),
        ("true" + " && true" * (_100_KB // 8), 1),
        ("x := 'a'" + " .. 'a'" * (_100_KB // 7), "a" * (_100_KB // 7 + 1)),
        ("'" + "x" * _100_KB + "'", "x" * _100_KB),
        (";".join(f"v{i} := {i}" for i in range(_100_KB // 10)) + "; v0", 0),
    ],
    ids=["statements", "sum", "comparisons", "conjunction", "concatenation", "string", "names"],
)
def test_100_kb_script_parses_and_runs(source: str, expected: object) -> None:
    assert len(source) >= _100_KB - 100
    assert parse_script(source)(aiobt.Blackboard.create()) == expected


async def test_100_kb_script_in_a_tree() -> None:
    code = "n := 0; " + "n += 1; " * (_100_KB // 8)
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(f'<Script code="{code}"/>'))
    async with tree:
        assert await tree.tick_once() is SUCCESS
    assert tree.root_blackboard().get("n") == _100_KB // 8
