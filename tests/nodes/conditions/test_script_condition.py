"""ScriptCondition: SUCCESS when the script's value is true, FAILURE when false; the value
must be a boolean under spec §2.4; load errors like Script, plus ``code=""``."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import Blackboard, NodeExecutionError, NodeStatus, ScriptSyntaxError
from aiobt.nodes.conditions import ScriptCondition
from aiobt.status import NodeType

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = pytest.mark.anyio


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def make_tree(body: str, bb: Blackboard | None = None) -> aiobt.Tree:
    tree: aiobt.Tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(body), bb)
    return tree


def test_script_condition_is_a_condition() -> None:
    registration = aiobt.BehaviorTreeFactory().registration("ScriptCondition")
    assert registration is not None
    assert registration.node_class is ScriptCondition
    assert registration.manifest.node_type is NodeType.CONDITION


@pytest.mark.parametrize(
    ("code", "expected"),
    [
        ("1 > 0", SUCCESS),
        ("1 &lt; 0", FAILURE),
        ("true", SUCCESS),
        ("false", FAILURE),
        ("1", SUCCESS),
        ("0", FAILURE),
        ("2.5", SUCCESS),  # a double is true when non-zero
        ("0.0", FAILURE),
        ("a == 5", SUCCESS),
        ("a != 5", FAILURE),
        ("a := 0; a == 0", SUCCESS),  # the last statement decides
        ("a > 1 &amp;&amp; a &lt; 10", SUCCESS),
    ],
)
async def test_script_condition_tests_the_value_of_the_last_statement(
    code: str, expected: NodeStatus
) -> None:
    bb = Blackboard.create()
    bb.set("a", 5)
    tree = make_tree(f'<ScriptCondition code="{code}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is expected


@pytest.mark.parametrize("code", ["2", "'true'", "'1'", "'abc'", "-1", "-0.5"])
async def test_script_condition_value_that_is_not_a_boolean_fails_the_tick(code: str) -> None:
    """Negative numbers too: BT.CPP checks the sign before the boolean conversion."""
    tree = make_tree(f'<ScriptCondition code="{code}"/>')
    async with tree:
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.registration_id == "ScriptCondition"


async def test_script_condition_runtime_error_names_the_node() -> None:
    tree = make_tree('<ScriptCondition code="missing > 1"/>')
    async with tree:
        with pytest.raises(NodeExecutionError, match="Variable not found: missing"):
            await tree.tick_exactly_once()


@pytest.mark.parametrize(
    ("value", "expected"),
    [("1 > 0", SUCCESS), ("1 < 0", FAILURE), (1, SUCCESS), (0, FAILURE)],
)
async def test_script_condition_code_from_blackboard(value: object, expected: NodeStatus) -> None:
    """A number held in the code entry is used as its text (the port is untyped)."""
    bb = Blackboard.create()
    bb.set("cond", value)
    tree = make_tree('<ScriptCondition code="{cond}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is expected


async def test_script_condition_code_from_blackboard_follows_changes() -> None:
    bb = Blackboard.create()
    bb.set("cond", "1 > 0")
    tree = make_tree('<ScriptCondition code="{cond}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("cond", "1 < 0")
        assert await tree.tick_exactly_once() is FAILURE
        bb.set("cond", "")
        with pytest.raises(NodeExecutionError, match="Empty Script"):
            await tree.tick_exactly_once()


@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        ("<ScriptCondition/>", "Missing port [code] in ScriptCondition"),
        ('<ScriptCondition code="{cond}"/>', "Missing port [code] in ScriptCondition"),
        ('<ScriptCondition code=""/>', "Empty Script"),
        ('<ScriptCondition code="   "/>', "Empty Script"),
    ],
    ids=["no-code", "missing-entry", "empty", "blanks"],
)
def test_script_condition_load_errors(body: str, fragment: str) -> None:
    """``code=""`` differs from BT.CPP, which loads it and fails each tick (bad_function_call)."""
    with pytest.raises(aiobt.LogicError) as info:
        make_tree(body)
    assert fragment in str(info.value)


def test_script_condition_syntax_error_fails_the_load_with_a_caret() -> None:
    with pytest.raises(ScriptSyntaxError) as info:
        make_tree('<ScriptCondition code="a &gt; "/>')
    assert str(info.value).rstrip().endswith("^")


async def test_script_condition_halt_resets_status_only() -> None:
    tree = make_tree('<ScriptCondition code="1 > 0"/>')
    node = tree.root_node
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        node.set_status(SUCCESS)
        node.halt_node()
        assert node.status is NodeStatus.IDLE
        assert await tree.tick_exactly_once() is SUCCESS


async def test_script_condition_sees_the_factory_scripting_enums() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_scripting_enum("RED", 1)
    bb = Blackboard.create()
    bb.set("color", 1)
    tree = factory.create_tree_from_text(wrap('<ScriptCondition code="color == RED"/>'), bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
