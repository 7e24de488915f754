"""Substitution rules (BT.CPP addSubstitutionRule / loadSubstitutionRuleFromJSON): what a
filter matches, the one winner when several do, the JSON format, and what the builder makes.

behaviortreepy (BT.CPP 4.8.2) exposes no substitution, so these pin aiobt's behaviour; the
matching follows BT.CPP's code (name, ID, or wildcards on the full path)."""

from __future__ import annotations

import pytest

import aiobt
from aiobt import NodeStatus, RegistrationError, XMLError
from aiobt.substitution import best_rule, parse_substitution_json, wildcards_match
from aiobt.testing import ScriptedAction, TestNode, TestNodeConfig, register_scripted, wrap_main

pytestmark = pytest.mark.anyio


@pytest.mark.parametrize(
    ("text", "pattern", "matches"),
    [
        ("mysub/action_1", "mysub/action_*", True),
        ("mysub/action_", "mysub/action_*", True),
        ("other/mysub/action_1", "mysub/action_*", False),
        ("a/b/c", "*", True),
        ("", "*", True),
        ("", "", True),
        ("abc", "a?c", True),
        ("ac", "a?c", False),
        ("a*b", "a*", True),
        ("Sequence::5", "*::?", True),
        ("Sequence::15", "*::?", False),
        ("aXbYc", "a*b*c", True),
        ("aXbY", "a*b*c", False),
        ("talk", "talk", True),
        ("talker", "talk", False),
    ],
)
def test_wildcards(text: str, pattern: str, matches: bool) -> None:
    assert wildcards_match(text, pattern) is matches


def _winner(*filters: str) -> str | None:
    rules = {f: f"rule for {f}" for f in filters}
    found = best_rule(rules, "act", "MyAction", "sub/act")
    return None if found is None else found[0]


def test_the_most_specific_rule_wins() -> None:
    assert _winner("*", "sub/*", "MyAction", "act", "sub/act") == "sub/act"
    assert _winner("*", "sub/*", "MyAction", "act") == "act"
    assert _winner("*", "sub/*", "MyAction") == "MyAction"
    assert _winner("*", "sub/*", "s?b/a*") == "sub/*"  # more literal characters
    assert _winner("su*", "*ct") == "su*"  # a tie: the first added
    assert _winner("*ct", "su*") == "*ct"
    assert _winner("other", "sub/x*") is None


SAMPLE = """
{
  "TestNodeConfigs": {
    "MyTest": {"async_delay": 2000, "return_status": "SUCCESS",
               "post_script": "msg ='message SUBSTITUED'"},
    "Scripted": {"return_status_script": "SUCCESS"}
  },
  "SubstitutionRules": {
    "mysub/action_*": "TestAction",
    "talk": "TestSaySomething",
    "last_action": "MyTest",
    "other": "Scripted"
  }
}
"""


def test_json_rules_in_file_order() -> None:
    rules = parse_substitution_json(SAMPLE)
    assert [(f, r if isinstance(r, str) else "config") for f, r in rules] == [
        ("mysub/action_*", "TestAction"),
        ("talk", "TestSaySomething"),
        ("last_action", "config"),
        ("other", "config"),
    ]
    assert rules[2][1] == TestNodeConfig(
        return_status=NodeStatus.SUCCESS, async_delay=2000, post_script="msg ='message SUBSTITUED'"
    )
    factory = aiobt.BehaviorTreeFactory()
    factory.load_substitution_rule_from_json(SAMPLE)
    assert list(factory.substitution_rules) == ["mysub/action_*", "talk", "last_action", "other"]
    factory.clear_substitution_rules()
    assert factory.substitution_rules == {}


def _one_config(body: str) -> str:
    return '{"TestNodeConfigs": {"T": ' + body + '}, "SubstitutionRules": {}}'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "{",
            "not JSON: Expecting property name enclosed in double quotes: line 1 column 2 (char 1)",
        ),
        ("[]", "the document must be a JSON object"),
        ("{}", 'the key "SubstitutionRules" is missing'),
        ('{"SubstitutionRules": []}', '"SubstitutionRules" must be an object'),
        (
            '{"SubstitutionRules": {"a": 1}}',
            "the rule [a] must name a TestNodeConfig or a registered ID (got 1)",
        ),
        ('{"TestNodeConfigs": [], "SubstitutionRules": {}}', '"TestNodeConfigs" must be an object'),
        (
            _one_config('{"async_delay": 5}'),
            "TestNodeConfig [T] must contain return_status or return_status_script",
        ),
        (
            _one_config('{"return_status": "IDLE"}'),
            'TestNodeConfig [T]: "return_status" must be RUNNING, SUCCESS, FAILURE or SKIPPED '
            '(got "IDLE")',
        ),
        (
            _one_config('{"return_status": "SUCCESS", "async_delay": "2s"}'),
            'TestNodeConfig [T]: "async_delay" must be an integer number of milliseconds '
            '(got "2s")',
        ),
        (
            _one_config('{"retrun_status": "SUCCESS"}'),
            "TestNodeConfig [T] has unknown keys 'retrun_status' (known: return_status, "
            "return_status_script, async_delay, success_script, failure_script, post_script)",
        ),
        (
            _one_config('{"return_status": "SUCCESS", "post_script": 3}'),
            'TestNodeConfig [T]: "post_script" must be a string (got 3)',
        ),
    ],
)
def test_json_errors(text: str, message: str) -> None:
    factory = aiobt.BehaviorTreeFactory()
    with pytest.raises(RegistrationError) as error:
        factory.load_substitution_rule_from_json(text)
    assert str(error.value) == f"load_substitution_rule_from_json: {message}"


def test_add_rule_replaces_and_checks() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.add_substitution_rule("a", "AlwaysSuccess")
    factory.add_substitution_rule("b", "AlwaysFailure")
    factory.add_substitution_rule("a", "AlwaysFailure")
    assert factory.substitution_rules == {"a": "AlwaysFailure", "b": "AlwaysFailure"}
    with pytest.raises(RegistrationError) as error:
        factory.add_substitution_rule("", "AlwaysSuccess")
    assert str(error.value) == "a substitution filter must be a non-empty string (got '')"
    with pytest.raises(RegistrationError) as error:
        factory.add_substitution_rule("c", 3)  # type: ignore[arg-type]
    assert str(error.value) == (
        "the substitution rule of [c] must be a registered ID or a TestNodeConfig (got 3)"
    )


def _factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", lambda node: NodeStatus.FAILURE)
    return factory


async def test_a_rule_builds_another_registered_node() -> None:
    factory = _factory()
    factory.add_substitution_rule("second", "AlwaysSuccess")
    tree = factory.create_tree_from_text(
        wrap_main('<Sequence><ForceSuccess><Act/></ForceSuccess><Act name="second"/></Sequence>')
    )
    assert await tree.tick_while_running() is NodeStatus.SUCCESS
    node = tree.subtrees[0].nodes[3]
    assert (type(node).__name__, node.registration_id, node.name, node.uid) == (
        "AlwaysSuccessNode",
        "AlwaysSuccess",
        "second",
        4,
    )


async def test_a_rule_builds_a_test_node_in_place_of_a_branch() -> None:
    """The branch is replaced: its children are not built (the uids continue after it)."""
    factory = _factory()
    factory.add_substitution_rule("Fallback::2", TestNodeConfig(return_status=NodeStatus.SUCCESS))
    tree = factory.create_tree_from_text(
        wrap_main("<Sequence><Fallback><Act/><Act/></Fallback><Act name='last'/></Sequence>")
    )
    assert [(n.uid, n.registration_id) for n in tree.iter_nodes()] == [
        (1, "Sequence"),
        (2, "TestNode"),
        (3, "Act"),
    ]
    assert await tree.tick_while_running() is NodeStatus.FAILURE


async def test_a_rule_replaces_a_whole_subtree() -> None:
    """As in BT.CPP: a SubTree matched (by name, "SubTree" or its path) is not expanded."""
    xml = (
        '<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main"><Sequence>'
        '<SubTree ID="Sub" name="mocked" _post="done:=1"/><SubTree ID="Sub"/></Sequence>'
        '</BehaviorTree><BehaviorTree ID="Sub"><AlwaysFailure/></BehaviorTree></root>'
    )
    factory = aiobt.BehaviorTreeFactory()
    factory.add_substitution_rule("mocked", TestNodeConfig(return_status=NodeStatus.SUCCESS))
    tree = factory.create_tree_from_text(xml)
    assert [info.instance_name for info in tree.subtrees] == ["", "Sub::3"]
    mocked = tree.subtrees[0].nodes[1]
    assert isinstance(mocked, TestNode) and mocked.full_path == "mocked"
    assert await tree.tick_while_running() is NodeStatus.FAILURE  # the real Sub fails
    assert tree.root_blackboard().get("done") == 1
    assert '<TestNode name="mocked" _uid="2" _post="done:=1"/>' in aiobt.write_tree_to_xml(tree)


def test_unknown_substitute_and_a_control_without_children_are_errors() -> None:
    factory = _factory()
    factory.add_substitution_rule("Act", "Nope")
    with pytest.raises(XMLError) as error:
        factory.create_tree_from_text(wrap_main("<Act/>"))
    assert str(error.value) == (
        "line 1: <Act>: Substituted Node ID [Nope] not found (substitution rule [Act])"
    )
    factory.add_substitution_rule("Act", "Sequence")
    with pytest.raises(XMLError) as error:
        factory.create_tree_from_text(wrap_main("<Act/>"))
    assert str(error.value) == (
        "line 1: <Act>: the substitution rule [Act] builds the control [Sequence], which needs "
        "children, in place of a node without any"
    )


def test_a_bad_test_node_config_is_an_error_at_creation() -> None:
    factory = _factory()
    factory.add_substitution_rule("Act", TestNodeConfig(return_status=NodeStatus.IDLE))
    with pytest.raises(XMLError) as error:
        factory.create_tree_from_text(wrap_main("<Act/>"))
    assert str(error.value) == (
        "line 1: <Act>, substitution rule [Act]: TestNode return_status resolved to invalid "
        "status (<NodeStatus.IDLE: 0>)"
    )


async def test_a_rule_can_name_a_scripted_leaf() -> None:
    """aiobt.testing's scripted leaves are registered IDs: a rule can build one."""
    factory = _factory()
    fake = register_scripted(
        factory, "FakeAct", ScriptedAction, returns=[NodeStatus.RUNNING, NodeStatus.SUCCESS]
    )
    factory.add_substitution_rule("*", "FakeAct")
    tree = factory.create_tree_from_text(wrap_main("<Act name='move'/>"))
    assert await tree.tick_while_running(0) is NodeStatus.SUCCESS
    assert fake["move"].counters.runs == 1
