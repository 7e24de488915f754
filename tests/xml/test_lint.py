"""Load-time lint: what BT.CPP loads but cannot be right is refused or warned about when the
tree is loaded, with its file and line.

* a condition whose value is an assignment (``_skipIf="battery = 3"``, a typo for ``==``):
  refused, before it can overwrite the entry (``aiobt.script.lint``);
* a built-in without a port it cannot tick without (``RetryUntilSuccessful`` without
  ``num_attempts``): refused (BT.CPP fails every tick);
* a document without ``BTCPP_format``: an ``aiobt.LoadWarning``, as BT.CPP prints one.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt import Blackboard, NodeExecutionError, NodeStatus, ScriptSyntaxError, XMLError
from aiobt.nodes.builtins import REQUIRED_PORTS

pytestmark = pytest.mark.anyio

SUCCESS = NodeStatus.SUCCESS
HERE = str(Path(__file__))


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4">\n<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n</root>'


def load(body: str, bb: Blackboard | None = None) -> aiobt.Tree:
    return aiobt.BehaviorTreeFactory().create_tree_from_text(wrap(body), bb)


# --------------------------------------------------------------------------------------------
# Conditions that assign


def test_skip_if_that_assigns_is_refused_with_a_caret() -> None:
    with pytest.raises(ScriptSyntaxError) as info:
        load('<AlwaysSuccess name="go" _skipIf="battery = 3"/>')
    assert str(info.value) == (
        'line 3, <AlwaysSuccess name="go"> _skipIf="battery = 3": a condition must test, not '
        "assign: [=] would overwrite the entry [battery] each time it is evaluated (write == "
        'to compare; to assign on purpose, do it in a statement of its own first: "n += 1; '
        'n > 3") (at line 1, column 9)\n'
        "    battery = 3\n"
        "            ^"
    )


@pytest.mark.parametrize(
    ("attribute", "code", "operator"),
    [
        ("_failureIf", "done := true", ":="),
        ("_successIf", "n += 1", "+="),
        ("_while", "a > 1; keep = 1", "="),
        ("_skipIf", "(x) = 2", "="),
    ],
)
def test_every_pre_condition_is_checked(attribute: str, code: str, operator: str) -> None:
    with pytest.raises(ScriptSyntaxError) as info:
        load(f'<AlwaysSuccess {attribute}="{code}"/>')
    assert info.value.detail.startswith(
        f"a condition must test, not assign: [{operator}] would overwrite the entry"
    )
    assert info.value.where == f'line 3, <AlwaysSuccess> {attribute}="{code}"'


def test_on_a_subtree_too() -> None:
    xml = wrap('<SubTree ID="Sub" _skipIf="x = 1"/>').replace(
        '<root BTCPP_format="4">',
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>',
    )
    with pytest.raises(ScriptSyntaxError, match=r'^line 3, <SubTree ID="Sub"> _skipIf='):
        aiobt.BehaviorTreeFactory().create_tree_from_text(xml)


def test_script_condition_and_precondition_are_conditions_too() -> None:
    with pytest.raises(ScriptSyntaxError) as condition:
        load('<ScriptCondition code="ready = 1"/>')
    assert condition.value.where == "line 3, <ScriptCondition>"
    assert condition.value.detail.startswith("a condition must test, not assign: [=]")
    with pytest.raises(ScriptSyntaxError) as precondition:
        load('<Precondition if="ready = 1"><AlwaysSuccess/></Precondition>')
    assert precondition.value.detail.startswith("a condition must test, not assign: [=]")


async def test_a_precondition_read_from_the_blackboard_is_checked_when_it_changes() -> None:
    bb = Blackboard.create()
    bb.set("test", "ready == 1")
    bb.set("ready", 1)
    tree = load('<Precondition if="{test}"><AlwaysSuccess/></Precondition>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        bb.set("test", "ready = 0")
        with pytest.raises(NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert isinstance(info.value.__cause__, ScriptSyntaxError)
    assert info.value.__cause__.where == 'line 3, <Precondition> if="{test}"'
    assert bb.get("ready") == 1  # refused before it ran


async def test_assigning_in_a_statement_before_the_test_is_fine() -> None:
    bb = Blackboard.create()
    bb.set("n", 0)
    tree = load('<AlwaysSuccess _skipIf="n += 1; n &gt; 1"/>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        assert await tree.tick_exactly_once() is NodeStatus.SKIPPED
    assert bb.get("n") == 2


def test_post_conditions_and_scripts_may_assign() -> None:
    load('<Script code="a := 1" _post="b := 2" _onSuccess="c = 1" _onFailure="d = 1"/>')


@pytest.mark.oracle
def test_btcpp_overwrites_the_entry() -> None:
    """Why aiobt refuses it: BT.CPP 4.8.2 loads it and overwrites ``battery``."""
    bt: Any = pytest.importorskip("behaviortreepy")
    bb = bt.Blackboard.create()
    bb.set_int("battery", 50)
    tree = bt.BehaviorTreeFactory().create_tree_from_text(
        wrap('<AlwaysSuccess _skipIf="battery = 1"/>'), bb
    )
    assert str(tree.tick_once()) == "NodeStatus.SKIPPED"
    assert bb.get_int("battery") == 1


# --------------------------------------------------------------------------------------------
# Required ports of the built-ins

#: A built-in without each of its required ports (the others written).
MISSING = [
    ("<Repeat><AlwaysSuccess/></Repeat>", "Repeat", "num_cycles"),
    ("<RetryUntilSuccessful><AlwaysSuccess/></RetryUntilSuccessful>", "RetryUntilSuccessful",
     "num_attempts"),
    ("<Timeout><AlwaysSuccess/></Timeout>", "Timeout", "msec"),
    ("<Delay><AlwaysSuccess/></Delay>", "Delay", "delay_msec"),
    ("<Sleep/>", "Sleep", "msec"),
    ('<SetBlackboard output_key="k"/>', "SetBlackboard", "value"),
    ('<SetBlackboard value="1"/>', "SetBlackboard", "output_key"),
    ("<UnsetBlackboard/>", "UnsetBlackboard", "key"),
]  # fmt: skip


@pytest.mark.parametrize(("body", "node", "port"), MISSING)
def test_missing_required_port_is_a_load_error(body: str, node: str, port: str) -> None:
    with pytest.raises(XMLError) as info:
        load(body)
    tag = body[1:].split(">")[0].split()[0].rstrip("/")
    assert str(info.value) == (
        f"line 3: <{tag}>: Missing required port [{port}] in {node}: it has no default "
        f'value (write {port}="...")'
    )
    assert info.value.line == 3


#: The built-ins whose constructor checks their required port itself, keeping BT.CPP's
#: message ("Missing port [queue] in LoopInt"), each without it.
CHECKED_BY_THE_NODE = {
    "Precondition": "<Precondition><AlwaysSuccess/></Precondition>",
    "LoopInt": "<LoopInt><AlwaysSuccess/></LoopInt>",
    "LoopBool": "<LoopBool><AlwaysSuccess/></LoopBool>",
    "LoopDouble": "<LoopDouble><AlwaysSuccess/></LoopDouble>",
    "LoopString": "<LoopString><AlwaysSuccess/></LoopString>",
    "SkipUnlessUpdated": "<SkipUnlessUpdated><AlwaysSuccess/></SkipUnlessUpdated>",
    "WaitValueUpdate": "<WaitValueUpdate><AlwaysSuccess/></WaitValueUpdate>",
    "Script": "<Script/>",
    "WasEntryUpdated": "<WasEntryUpdated/>",
    "ScriptCondition": "<ScriptCondition/>",
}


def test_every_required_port_is_covered() -> None:
    expected = {
        (node, port)
        for node, ports in REQUIRED_PORTS.items()
        if node not in CHECKED_BY_THE_NODE
        for port in ports
    }
    assert {(node, port) for _, node, port in MISSING} == expected
    for node, body in CHECKED_BY_THE_NODE.items():
        assert node in REQUIRED_PORTS
        with pytest.raises(XMLError, match=rf"^line 3: <{node}>: Missing (port|parameter)"):
            load(body)


def test_the_error_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "retry.xml"
    path.write_text(wrap('<Sequence>\n<RetryUntilSuccessful name="r"><Sleep msec="1"/>'
                         "</RetryUntilSuccessful></Sequence>"))  # fmt: skip
    with pytest.raises(XMLError) as info:
        aiobt.BehaviorTreeFactory().create_tree_from_file(path)
    assert (info.value.filename, info.value.line) == (str(path), 4)
    assert str(info.value).startswith(f'File "{path}", line 4: <RetryUntilSuccessful name="r">')


def test_ports_given_through_the_blackboard_or_a_subtree_model_count() -> None:
    load('<Sleep msec="{ms}"/>')
    load("<Switch2><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/></Switch2>")  # all optional


# --------------------------------------------------------------------------------------------
# BTCPP_format


NO_FORMAT = '<root>\n  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>\n</root>\n'
MESSAGE = 'The first tag of the XML (<root>) should contain the attribute [BTCPP_format="4"]'


def test_missing_format_warns_with_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "old.xml"
    path.write_text("\n" + NO_FORMAT)
    with pytest.warns(aiobt.LoadWarning) as caught:
        aiobt.BehaviorTreeFactory().create_tree_from_file(path)
    (record,) = caught
    warning = record.message
    assert isinstance(warning, aiobt.LoadWarning)
    assert str(warning) == f'File "{path}", line 2: {MESSAGE}'
    assert (warning.filename, warning.line, warning.message) == (str(path), 2, MESSAGE)


@pytest.mark.parametrize(
    "load_it",
    [
        lambda f, path: f.create_tree_from_text(NO_FORMAT),
        lambda f, path: f.create_tree_from_file(path),
        lambda f, path: f.register_behavior_tree_from_text(NO_FORMAT),
        lambda f, path: f.register_behavior_tree_from_file(path),
    ],
    ids=["create_tree_from_text", "create_tree_from_file", "register_text", "register_file"],
)
def test_the_warning_points_at_the_callers_line(load_it: Any, tmp_path: Path) -> None:
    path = tmp_path / "old.xml"
    path.write_text(NO_FORMAT)
    factory = aiobt.BehaviorTreeFactory()
    with pytest.warns(aiobt.LoadWarning, match=r"BTCPP_format") as caught:
        load_it(factory, path)
    # The lambda above is the caller: the warning is reported at this file.
    assert [record.filename for record in caught] == [HERE]


def test_every_call_warns_again() -> None:
    factory = aiobt.BehaviorTreeFactory()
    for _ in range(2):  # the second call reads the cached document: it still warns
        with pytest.warns(aiobt.LoadWarning):
            factory.create_tree_from_text(NO_FORMAT)


def test_a_document_with_the_format_loads_silently() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        aiobt.BehaviorTreeFactory().create_tree_from_text(wrap("<AlwaysSuccess/>"))
