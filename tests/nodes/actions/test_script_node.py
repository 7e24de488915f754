"""Script: runs its code for the side effects, always SUCCESS; parse errors at load time;
``code="{key}"`` re-read on every tick and re-parsed only when it changed."""

from __future__ import annotations

import pytest

import aiobt
import aiobt.script
from aiobt import Blackboard, NodeExecutionError, NodeStatus, ScriptSyntaxError
from aiobt.nodes.actions import ScriptNode, _script_code
from aiobt.script import CompiledScript

SUCCESS = NodeStatus.SUCCESS


# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = pytest.mark.anyio


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def make_tree(body: str, bb: Blackboard | None = None) -> aiobt.Tree:
    tree: aiobt.Tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(body), bb)
    return tree


@pytest.fixture
def parse_count(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Every text the Script/ScriptCondition nodes hand to the parser, in order."""
    parsed: list[str] = []
    real = aiobt.script.parse_script

    def counting(code: str) -> CompiledScript:
        parsed.append(code)
        return real(code)

    monkeypatch.setattr(_script_code, "parse_script", counting)
    return parsed


async def test_script_runs_code_and_returns_success() -> None:
    tree = make_tree("<Script code=\"a := 5; b := a + 1; msg := 'hi'\"/>")
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
    bb = tree.root_blackboard()
    assert (bb.get("a"), bb.get("b"), bb.get("msg")) == (5, 6.0, "hi")


@pytest.mark.parametrize("code", ["0", "false", "1 > 2", "'text'", "a := 0"])
async def test_script_ignores_the_value_of_its_code(code: str) -> None:
    tree = make_tree(f'<Script code="{code}"/>')
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS


async def test_script_runtime_error_names_the_node() -> None:
    tree = make_tree('<Script code="b := a + 1"/>')
    async with tree:
        with pytest.raises(NodeExecutionError, match="Variable not found: a") as info:
            await tree.tick_exactly_once()
    assert info.value.node_path == "Script::1"
    assert info.value.registration_id == "Script"


async def test_script_empty_code_succeeds_doing_nothing() -> None:
    tree = make_tree('<Script code=""/>')
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
    assert tree.root_blackboard().get_keys() == []


async def test_script_code_from_blackboard_is_reparsed_only_when_it_changes(
    parse_count: list[str],
) -> None:
    bb = Blackboard.create()
    bb.set("prog", "z := 9")
    tree = make_tree('<Script code="{prog}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        assert await tree.tick_exactly_once() is SUCCESS
        assert bb.get("z") == 9
        bb.set("prog", "z := z + 1")
        assert await tree.tick_exactly_once() is SUCCESS
        assert await tree.tick_exactly_once() is SUCCESS
    assert bb.get("z") == 11.0
    assert parse_count == ["z := 9", "z := z + 1"]


async def test_script_literal_code_is_parsed_once(parse_count: list[str]) -> None:
    tree = make_tree('<Script code="n := 1"/>')
    async with tree:
        for _ in range(3):
            assert await tree.tick_exactly_once() is SUCCESS
    assert parse_count == ["n := 1"]


async def test_script_code_from_blackboard_that_becomes_empty_does_nothing() -> None:
    """Differs from BT.CPP 4.10, where re-parsing "" fails with "Empty Script"."""
    bb = Blackboard.create()
    bb.set("prog", "n := 1")
    tree = make_tree('<Script code="{prog}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("prog", "")
        bb.unset("n")
        assert await tree.tick_exactly_once() is SUCCESS
    assert bb.get_entry("n") is None


async def test_script_code_from_blackboard_with_syntax_error_fails_the_tick() -> None:
    bb = Blackboard.create()
    bb.set("prog", "n := 1")
    tree = make_tree('<Script code="{prog}"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("prog", "n := (1")
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert isinstance(info.value.__cause__, ScriptSyntaxError)


async def test_script_code_entry_removed_after_load_fails_the_tick() -> None:
    bb = Blackboard.create()
    bb.set("prog", "n := 1")
    tree = make_tree('<Script code="{prog}"/>', bb)
    async with tree:
        bb.unset("prog")
        with pytest.raises(NodeExecutionError, match=r"Missing port \[code\] in Script"):
            await tree.tick_exactly_once()


def _declared_empty(key: str) -> Blackboard:
    bb = Blackboard.create()
    bb.create_entry(key)
    return bb


@pytest.mark.parametrize(
    ("body", "bb", "fragment"),
    [
        ("<Script/>", None, "Missing port [code] in Script"),
        ('<Script code="{prog}"/>', None, "Missing port [code] in Script"),
        ('<Script code="{prog}"/>', _declared_empty("prog"), "Missing port [code] in Script"),
        ('<Script code="   "/>', None, "Empty Script"),
        ('<Script code=" \t "/>', None, "Empty Script"),
    ],
    ids=["no-code", "missing-entry", "empty-entry", "blanks", "blanks-and-tab"],
)
def test_script_load_errors(body: str, bb: Blackboard | None, fragment: str) -> None:
    with pytest.raises(aiobt.LogicError) as info:
        make_tree(body, bb)
    assert fragment in str(info.value)


def test_script_blank_code_from_blackboard_is_a_load_error() -> None:
    bb = Blackboard.create()
    bb.set("prog", "   ")
    with pytest.raises(ScriptSyntaxError, match="Empty Script"):
        make_tree('<Script code="{prog}"/>', bb)


def test_script_syntax_error_fails_the_load_with_a_caret() -> None:
    with pytest.raises(ScriptSyntaxError) as info:
        make_tree('<Script code="a := (1 + "/>')
    message = str(info.value)
    assert "a := (1 +" in message
    assert message.rstrip().endswith("^")
    assert "<Script" in message  # the builder says where the script was written


def test_script_code_entry_of_another_type_is_a_load_error() -> None:
    """``code`` is a string port: an int entry clashes when the tree is built (BT.CPP too)."""
    bb = Blackboard.create()
    bb.set("prog", 5)
    with pytest.raises(aiobt.PortError, match=r"port \[prog\] was initially created with type"):
        make_tree('<Script code="{prog}"/>', bb)


async def test_script_halt_resets_status_and_keeps_the_compiled_script(
    parse_count: list[str],
) -> None:
    tree = make_tree('<Script code="n := 1"/>')
    node = tree.root_node
    assert isinstance(node, ScriptNode)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        node.set_status(SUCCESS)
        node.halt_node()
        assert node.status is NodeStatus.IDLE
        assert await tree.tick_exactly_once() is SUCCESS
    assert parse_count == ["n := 1"]


async def test_script_sees_the_factory_scripting_enums() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_scripting_enum("RED", 1)
    tree = factory.create_tree_from_text(wrap('<Script code="c := RED; d := RED + 1"/>'))
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
    bb = tree.root_blackboard()
    assert (bb.get("c"), bb.get("d")) == (1.0, 2.0)
