"""Run-time script errors point at the text: the node that owns the script, the attribute,
the file and line of its element, and the script with a caret under what failed.

BT.CPP 4.10 raises pre- and post-condition errors outside the node's own ``try``, so it
blames the parent (and at the root nothing wraps them); aiobt blames the owner
(docs/differences.md). Everything else keeps BT.CPP's rule: one ``NodeExecutionError`` from
the innermost node, the original ``ScriptError`` as its ``__cause__``.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

import aiobt
from aiobt import Blackboard, NodeExecutionError, NodeStatus, ScriptError, ScriptSyntaxError

pytestmark = pytest.mark.anyio

RUNNING = NodeStatus.RUNNING


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4">\n<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n</root>'


async def tick_error(xml: str, bb: Blackboard | None = None) -> NodeExecutionError:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml, bb)
    async with tree:
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    return info.value


def cause(error: NodeExecutionError) -> ScriptError:
    assert isinstance(error.__cause__, ScriptError)
    return error.__cause__


async def test_pre_condition_error_names_the_owner_not_the_parent() -> None:
    xml = wrap('<Sequence>\n  <AlwaysSuccess name="open" _skipIf="door + 1 > 2"/>\n</Sequence>')
    error = await tick_error(xml)
    assert (error.node_path, error.registration_id) == ("open", "AlwaysSuccess")
    assert str(error) == (
        "Exception in node 'open' [AlwaysSuccess]: "
        'line 4, <AlwaysSuccess name="open"> _skipIf="door + 1 > 2": '
        "Variable not found: door (at line 1, column 1)\n"
        "    door + 1 > 2\n"
        "    ^"
    )
    located = cause(error)
    assert located.detail == "Variable not found: door"
    assert (located.line, located.column, located.script) == (1, 1, "door + 1 > 2")
    assert located.where == 'line 4, <AlwaysSuccess name="open"> _skipIf="door + 1 > 2"'


async def test_error_at_the_root_is_wrapped_too() -> None:
    error = await tick_error(wrap("<AlwaysSuccess _onSuccess=\"y := 'a' - 1\"/>"))
    assert error.node_path == "AlwaysSuccess::1"
    assert str(error) == (
        "Exception in node 'AlwaysSuccess::1' [AlwaysSuccess]: "
        "line 3, <AlwaysSuccess> _onSuccess=\"y := 'a' - 1\": "
        "Operation not permitted: [str] - [int] (at line 1, column 10)\n"
        "    y := 'a' - 1\n"
        "             ^"
    )


@pytest.mark.parametrize(
    ("attributes", "attribute", "caret_line"),
    [
        ('_failureIf="missing"', "_failureIf", "    ^"),
        ('_successIf="1 &lt; missing"', "_successIf", "        ^"),
        ('_while="missing"', "_while", "    ^"),
        ('_post="x = 1"', "_post", "      ^"),
        ('_onSuccess="x = 1"', "_onSuccess", "      ^"),
    ],
)
async def test_every_condition_attribute_is_named(
    attributes: str, attribute: str, caret_line: str
) -> None:
    error = await tick_error(wrap(f"<Sequence><AlwaysSuccess {attributes}/></Sequence>"))
    assert error.node_path == "AlwaysSuccess::2"
    located = cause(error)
    assert located.where is not None
    assert located.where.startswith(f"line 3, <AlwaysSuccess> {attribute}=")
    assert str(located).endswith("\n" + caret_line)


async def test_on_failure_error() -> None:
    error = await tick_error(wrap('<AlwaysFailure name="f" _onFailure="n += 1"/>'))
    assert str(cause(error)) == (
        'line 3, <AlwaysFailure name="f"> _onFailure="n += 1": '
        "The blackboard entry [n] doesn't exist, yet.\n"
        "If you want to create a new one, use the operator [:=] instead of [+=] "
        "(at line 1, column 3)\n"
        "    n += 1\n"
        "      ^"
    )


async def test_a_value_that_is_no_boolean_points_at_the_value() -> None:
    error = await tick_error(wrap('<AlwaysSuccess _skipIf="a := 2; a"/>'))
    assert str(cause(error)) == (
        'line 3, <AlwaysSuccess> _skipIf="a := 2; a": '
        "Implicit casting to bool is not allowed (value 2) (at line 1, column 9)\n"
        "    a := 2; a\n"
        "            ^"
    )


async def test_while_error_while_running_names_the_running_node() -> None:
    xml = wrap(
        '<KeepRunningUntilFailure name="loop" _while="keep">'
        "<AlwaysSuccess/></KeepRunningUntilFailure>"
    )
    bb = Blackboard.create()
    bb.set("keep", True)
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml, bb)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        bb.unset("keep")
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.node_path == "loop"
    assert cause(info.value).where == (
        'line 3, <KeepRunningUntilFailure name="loop"> _while="keep"'
    )


async def test_on_halted_error_is_located() -> None:
    xml = wrap(
        '<KeepRunningUntilFailure name="loop" _onHalted="h = 1">'
        "<AlwaysSuccess/></KeepRunningUntilFailure>"
    )
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        with pytest.raises(NodeExecutionError) as info:
            await tree.halt_tree()
    assert info.value.node_path == "loop"
    assert str(cause(info.value)).startswith(
        'line 3, <KeepRunningUntilFailure name="loop"> _onHalted="h = 1": '
        "The blackboard entry [h] doesn't exist, yet."
    )


async def test_script_node_code() -> None:
    error = await tick_error(wrap('<Sequence>\n<Script name="s" code="a := b * 2"/></Sequence>'))
    assert (error.node_path, error.registration_id) == ("s", "Script")
    assert str(error) == (
        "Exception in node 's' [Script]: "
        'line 4, <Script name="s"> code="a := b * 2": '
        "Variable not found: b (at line 1, column 6)\n"
        "    a := b * 2\n"
        "         ^"
    )


async def test_script_condition_value() -> None:
    error = await tick_error(wrap("<ScriptCondition code=\"'yes'\"/>"))
    assert str(cause(error)) == (
        "line 3, <ScriptCondition> code=\"'yes'\": "
        "[Any::convert]: no known safe conversion between [str] and [bool] "
        "(at line 1, column 1)\n"
        "    'yes'\n"
        "    ^"
    )


async def test_precondition_if() -> None:
    xml = wrap('<Precondition if="battery &gt; low"><AlwaysSuccess/></Precondition>')
    bb = Blackboard.create()
    bb.set("battery", 50)
    error = await tick_error(xml, bb)
    assert error.registration_id == "Precondition"
    assert str(cause(error)) == (
        'line 3, <Precondition> if="battery > low": '
        "Variable not found: low (at line 1, column 11)\n"
        "    battery > low\n"
        "              ^"
    )


async def test_code_read_from_the_blackboard_shows_the_text_that_ran() -> None:
    bb = Blackboard.create()
    bb.set("code", "a := 1")
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap('<Script code="{code}"/>'), bb)
    async with tree:
        await tree.tick_exactly_once()
        bb.set("code", "a := a .. 'x' - 1")
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
        assert str(cause(info.value)) == (
            'line 3, <Script> code="{code}": '
            "Operation not permitted: [str] - [int] (at line 1, column 15)\n"
            "    a := a .. 'x' - 1\n"
            "                  ^"
        )
        bb.set("code", "a := (")
        with pytest.raises(NodeExecutionError) as syntax:
            await tree.tick_exactly_once()
        original = syntax.value.__cause__
        assert isinstance(original, ScriptSyntaxError)
        assert original.where == 'line 3, <Script> code="{code}"'
        bb.unset("code")
        with pytest.raises(NodeExecutionError) as missing:
            await tree.tick_exactly_once()
        assert str(cause(missing.value)) == (
            'line 3, <Script> code="{code}": '
            "Missing port [code] in Script (entry [code] is missing)"
        )


async def test_multi_line_script() -> None:
    error = await tick_error(wrap('<Script code="a := 1;&#10;b := a + c"/>'))
    assert str(cause(error)).endswith(
        "Variable not found: c (at line 2, column 10)\n    b := a + c\n             ^"
    )


async def test_file_and_subtree_location(tmp_path: Path) -> None:
    (tmp_path / "sub.xml").write_text(
        '<root BTCPP_format="4">\n'
        '  <BehaviorTree ID="Dock">\n'
        "    <Sequence>\n"
        '      <AlwaysSuccess name="plug" _post="charge = 1"/>\n'
        "    </Sequence>\n"
        "  </BehaviorTree>\n"
        "</root>\n"
    )
    main = tmp_path / "main.xml"
    main.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="Main">\n'
        '  <include path="sub.xml"/>\n'
        '  <BehaviorTree ID="Main"><SubTree ID="Dock" name="dock"/></BehaviorTree>\n'
        "</root>\n"
    )
    tree = aiobt.BehaviorTreeFactory().create_tree_from_file(main)
    async with tree:
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.node_path == "dock/plug"
    sub = Path(main.parent, "sub.xml")
    assert cause(info.value).where == (
        f'File "{sub}", line 4, <AlwaysSuccess name="plug"> _post="charge = 1"'
    )


async def test_error_escaping_a_descendant_passes_its_ancestors_unchanged() -> None:
    xml = wrap(
        '<Sequence name="outer" _onSuccess="unused := 1">'
        '<Fallback><Script name="bad" code="q := undefined"/></Fallback></Sequence>'
    )
    error = await tick_error(xml)
    assert (error.node_path, error.registration_id) == ("bad", "Script")
    assert cause(error).where == 'line 3, <Script name="bad"> code="q := undefined"'


async def test_a_node_built_by_hand_names_the_attribute() -> None:
    from aiobt.nodes.tree_node import Conditions, NodeConfig
    from aiobt.script import parse_script

    node = aiobt.BehaviorTreeFactory().registration("AlwaysSuccess")
    assert node is not None
    built = node.builder("alone", NodeConfig(Blackboard.create(), path="alone"))
    conditions = Conditions()
    conditions.post = parse_script("z = 2")
    built._conditions = conditions
    with pytest.raises(NodeExecutionError) as info:
        built.execute_tick()
    assert cause(info.value).where == '_post="z = 2"'


def test_located_error_pickles() -> None:
    error = ScriptError("Variable not found: x")
    error.locate('line 3, <A> _skipIf="x"', "x", 1, 1)
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is ScriptError
    assert str(copy) == str(error)
    assert (copy.detail, copy.where, copy.script, copy.line, copy.column) == (
        "Variable not found: x",
        'line 3, <A> _skipIf="x"',
        "x",
        1,
        1,
    )


def test_an_error_not_located_reads_as_btcpp_s_message() -> None:
    assert str(ScriptError("Variable not found: x")) == "Variable not found: x"
