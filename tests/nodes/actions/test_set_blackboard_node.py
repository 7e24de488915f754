"""SetBlackboard: writes a literal string or copies an entry into the entry named by
``output_key``, with BT.CPP 4.10's typing rules (spec §5.22, §9.6 item 82)."""

from __future__ import annotations

from enum import IntEnum

import pytest

import aiobt
from aiobt import Blackboard, NodeExecutionError, NodeStatus
from aiobt.blackboard import EMPTY

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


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


async def test_literal_into_new_key_creates_a_string_typed_entry() -> None:
    tree = make_tree('<SetBlackboard value="42" output_key="k"/>')
    assert await tick(tree) is SUCCESS
    entry = tree.root_blackboard().get_entry("k")
    assert entry is not None
    assert (entry.value, entry.type, entry.sequence_id) == ("42", str, 1)


async def test_literal_entry_is_string_locked_for_later_scripts() -> None:
    """BT.CPP 4.10: ``k := 6`` after SetBlackboard fails with a type error."""
    tree = make_tree(
        '<Sequence><SetBlackboard value="42" output_key="k"/><Script code="k := 6"/></Sequence>'
    )
    error = await tick_error(tree)
    assert error.registration_id == "Script"
    assert tree.root_blackboard().get("k") == "42"


async def test_empty_literal_is_written() -> None:
    tree = make_tree('<SetBlackboard value="" output_key="k"/>')
    assert await tick(tree) is SUCCESS
    assert tree.root_blackboard().get("k") == ""


async def test_copy_takes_the_type_and_value_of_the_source() -> None:
    bb = Blackboard.create()
    bb.set("src", 5)
    tree = make_tree('<SetBlackboard value="{src}" output_key="dst"/>', bb)
    assert await tick(tree) is SUCCESS
    entry = bb.get_entry("dst")
    assert entry is not None
    assert (entry.value, entry.type) == (5, int)


async def test_copy_of_a_script_value_can_be_used_in_arithmetic() -> None:
    tree = make_tree(
        '<Sequence><Script code="a := 5"/><SetBlackboard value="{a}" output_key="b"/>'
        '<Script code="r := b + 1"/></Sequence>'
    )
    assert await tick(tree) is SUCCESS
    assert tree.root_blackboard().get("r") == 6.0


@pytest.mark.parametrize("value", [" {src} ", "{src}"])
async def test_copy_source_pointer_may_have_surrounding_spaces(value: str) -> None:
    bb = Blackboard.create()
    bb.set("src", 3)
    tree = make_tree(f'<SetBlackboard value="{value}" output_key="dst"/>', bb)
    assert await tick(tree) is SUCCESS
    assert bb.get("dst") == 3


async def test_copy_of_a_never_written_source_fails_and_leaves_destination_empty() -> None:
    tree = make_tree('<SetBlackboard value="{nope}" output_key="dst"/>')
    assert await tick(tree) is FAILURE
    bb = tree.root_blackboard()
    assert sorted(bb.get_keys()) == ["dst", "nope"]
    dst = bb.get_entry("dst")
    assert dst is not None
    assert dst.value is EMPTY


async def test_copy_of_a_removed_source_is_an_error() -> None:
    bb = Blackboard.create()
    bb.set("src", 1)
    tree = make_tree(
        '<Sequence><UnsetBlackboard key="src"/>'
        '<SetBlackboard value="{src}" output_key="dst"/></Sequence>',
        bb,
    )
    await tick_error(tree, r"Can't find the port referred by \[value\]")


async def test_copy_value_equals_sign_copies_the_entry_named_value() -> None:
    """Differs from BT.CPP, which looks up the key "=" and fails."""
    bb = Blackboard.create()
    bb.set("value", 3)
    tree = make_tree('<SetBlackboard value="{=}" output_key="dst"/>', bb)
    assert await tick(tree) is SUCCESS
    assert bb.get("dst") == 3


# The port ``num_cycles="{n}"`` of Repeat declares ``n`` as an int entry when the tree is built.
_INT_N = '<Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat>'


@pytest.mark.parametrize(("text", "expected"), [("3", 3), ("2.5", 2), ("0", 0)])
async def test_string_into_typed_entry_is_converted(text: str, expected: int) -> None:
    tree = make_tree(f'<Sequence><SetBlackboard value="{text}" output_key="n"/>{_INT_N}</Sequence>')
    assert await tree.tick_while_running() is SUCCESS
    entry = tree.root_blackboard().get_entry("n")
    assert entry is not None
    assert (entry.value, type(entry.value), entry.type) == (expected, int, int)


async def test_string_into_typed_entry_that_does_not_convert_is_an_error() -> None:
    tree = make_tree(f'<Sequence><SetBlackboard value="abc" output_key="n"/>{_INT_N}</Sequence>')
    await tick_error(tree, r"Can't convert string \[abc\] to type \[int\]")


async def test_string_into_existing_int_entry_is_converted() -> None:
    bb = Blackboard.create()
    bb.set("x", 1)
    tree = make_tree('<SetBlackboard value="7" output_key="x"/>', bb)
    assert await tick(tree) is SUCCESS
    assert bb.get("x") == 7


async def test_untyped_destination_takes_the_value_and_stays_untyped() -> None:
    """Differs from BT.CPP, which stores an empty value when writing a literal here."""
    bb = Blackboard.create()
    bb.create_entry("x")
    bb.set("n", 5)
    tree = make_tree(
        '<Sequence><SetBlackboard value="7" output_key="x"/>'
        '<SetBlackboard value="{n}" output_key="x"/></Sequence>',
        bb,
    )
    assert await tick(tree) is SUCCESS
    entry = bb.get_entry("x")
    assert entry is not None
    assert (entry.value, entry.type, entry.sequence_id) == (5, None, 2)


async def test_copy_of_another_number_type_onto_a_typed_destination_is_an_error() -> None:
    """As BT.CPP's set<Any>: even a number that would fit is refused."""
    bb = Blackboard.create()
    bb.set("x", 1.5)
    bb.set("y", 3)
    tree = make_tree('<SetBlackboard value="{y}" output_key="x"/>', bb)
    error = await tick_error(tree)
    assert str(error) == (
        "Exception in node 'SetBlackboard::1' [SetBlackboard]: Blackboard::set(x): once "
        "declared, the type of a port shall not change. Previously declared type [float], "
        "current type [int]"
    )
    assert bb.get("x") == 1.5


@pytest.mark.parametrize("made_by", ["script", "blackboard"])
async def test_copy_of_text_onto_a_double_entry_that_does_not_convert_is_an_error(
    made_by: str,
) -> None:
    """Issue 12: a double entry and a string entry, as BT.CPP ("Can't convert string"),
    whether the double entry is typed (bb.set) or was made by a script (x := 1.5)."""
    bb = Blackboard.create()
    script = ""
    if made_by == "script":
        script = "<Script code=\"x := 1.5; s := 'abc'\"/>"
    else:
        bb.set("x", 1.5)
        bb.set("s", "abc")
    tree = make_tree(
        f'<Sequence>{script}<SetBlackboard value="{{s}}" output_key="x"/></Sequence>', bb
    )
    error = await tick_error(tree)
    assert str(error).endswith(
        "[SetBlackboard]: Can't convert string [abc] to type [float]: Can't convert string "
        "[abc] to double"
    )
    assert bb.get("x") == 1.5


@pytest.mark.parametrize(
    ("script", "literal", "expected"),
    [
        ("v := 1", "42", 42),
        ("v := 1.5", "42", 42.0),
        ("v := 1", "4.5", 4),  # the int converter takes the longest integer prefix
        ("v := 'text'", "42", "42"),  # a string entry stays a string entry
    ],
)
async def test_literal_into_a_script_entry_takes_the_type_of_its_value(
    script: str, literal: str, expected: object
) -> None:
    """Issue 12: ``value := 1`` then ``value="42"`` gives the int 42, not the string '42'
    (BT.CPP stores an empty value: docs/differences.md). The entry stays untyped."""
    tree = make_tree(
        f'<Sequence><Script code="{script}"/>'
        f'<SetBlackboard value="{literal}" output_key="v"/></Sequence>'
    )
    assert await tick(tree) is SUCCESS
    entry = tree.root_blackboard().get_entry("v")
    assert entry is not None
    assert (entry.value, type(entry.value), entry.type) == (expected, type(expected), None)


async def test_literal_into_a_script_int_entry_that_does_not_convert_is_an_error() -> None:
    tree = make_tree(
        '<Sequence><Script code="v := 1"/><SetBlackboard value="abc" output_key="v"/></Sequence>'
    )
    error = await tick_error(tree)
    assert str(error).endswith(
        "Can't convert string [abc] to type [int]: Can't convert string [abc] to integer"
    )
    assert tree.root_blackboard().get("v") == 1


async def test_literal_into_a_script_enum_entry_uses_the_scripting_enums() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_scripting_enum("GREEN", 2)

    class Color(IntEnum):
        RED = 1
        GREEN = 2

    bb = Blackboard.create()
    bb.create_entry("c").value = Color.RED
    tree = factory.create_tree_from_text(wrap('<SetBlackboard value="GREEN" output_key="c"/>'), bb)
    assert await tick(tree) is SUCCESS
    assert bb.get("c") is Color.GREEN


async def test_type_clash_with_typed_destination_is_a_blackboard_error() -> None:
    bb = Blackboard.create()
    bb.set("x", 1)
    bb.set("y", 2.5)
    tree = make_tree('<SetBlackboard value="{y}" output_key="x"/>', bb)
    await tick_error(tree, "once declared, the type of a port shall not")
    assert bb.get("x") == 1


async def test_output_key_from_blackboard_names_the_destination() -> None:
    bb = Blackboard.create()
    bb.set("k", "dst")
    tree = make_tree('<SetBlackboard value="5" output_key="{k}"/>', bb)
    assert await tick(tree) is SUCCESS
    assert (bb.get("k"), bb.get("dst")) == ("dst", "5")


async def test_root_prefixed_output_key_writes_the_root_blackboard() -> None:
    tree = make_tree(
        '<SubTree ID="Sub"/>',
        None,
        '<BehaviorTree ID="Sub"><SetBlackboard value="5" output_key="@g"/></BehaviorTree>',
    )
    assert await tick(tree) is SUCCESS
    assert tree.root_blackboard().get("g") == "5"


async def test_string_typed_parent_entry_refuses_a_double_from_an_autoremapped_subtree() -> None:
    """Conformance case set_blackboard_into_subtree_remap: BT.CPP 4.10 raises here (4.8.2,
    whose SubTree literals are strings, stores "2.2")."""
    tree = make_tree(
        '<Sequence><SetBlackboard output_key="pos" value="0"/>'
        '<SubTree ID="Upd" _autoremap="true" new_pos="2.2"/></Sequence>',
        None,
        '<BehaviorTree ID="Upd"><Sequence><SetBlackboard output_key="pos" value="3.0"/>'
        '<SetBlackboard output_key="pos" value="{new_pos}"/></Sequence></BehaviorTree>',
    )
    error = await tick_error(tree, "once declared, the type of a port shall not change")
    assert error.node_path == "Upd::3/SetBlackboard::6"
    assert tree.root_blackboard().get("pos") == "3.0"


async def test_empty_output_key_fails_the_tick() -> None:
    # A missing value or output_key is a load error: tests/xml/test_lint.py.
    tree = make_tree('<SetBlackboard value="1" output_key=""/>')
    error = await tick_error(tree)
    assert "port [output_key] is empty" in str(error)


async def test_set_blackboard_halt_resets_status_only() -> None:
    tree = make_tree('<SetBlackboard value="1" output_key="x"/>')
    node = tree.root_node
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        node.set_status(SUCCESS)
        node.halt_node()
        assert node.status is NodeStatus.IDLE
        assert await tree.tick_exactly_once() is SUCCESS
    entry = tree.root_blackboard().get_entry("x")
    assert entry is not None
    assert entry.sequence_id == 2
