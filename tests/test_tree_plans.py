"""Tree plans: ``create_tree()`` of a tree created before builds its nodes from a kept plan
(aiobt/xml/plan.py), and must give the same tree as building it from its definition: the
same nodes, ports, scripts and scopes, the same behaviour, the same errors; a plan never
outlives the registrations it was made with, and the plans are bounded."""

from __future__ import annotations

import enum
from collections.abc import Callable, Iterator
from typing import Any

import pytest

import aiobt
import aiobt.factory
import aiobt.xml.builder
from aiobt import NodeStatus, input_port
from aiobt.errors import PortError, UnknownNodeError, XMLError
from aiobt.nodes.actions.always_success_node import AlwaysSuccessNode
from aiobt.nodes.tree_node import Conditions
from aiobt.xml.plan import TreePlan

SUCCESS = NodeStatus.SUCCESS

#: SubTrees (two instances of one, remapped, a literal, a model default, _autoremap),
#: Scripts, pre- and post-conditions, typed ports through the blackboard.
XML = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="count := 0; state := 'start'"/>
      <SubTree ID="Step" name="first" value="{a}" by="2"/>
      <SubTree ID="Step" name="second" value="{b}"/>
      <Count _skipIf="count &gt; 100" _post="state := 'counted'" amount="{a}"/>
      <Fallback>
        <AlwaysFailure _onFailure="failed := true"/>
        <SubTree ID="Tail" _autoremap="true"/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Step">
    <Sequence>
      <Script code="value := by * 10"/>
      <Count amount="{value}" _successIf="by == 0"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Tail"><Script code="tail := state + '!'"/></BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Step"><input_port name="value"/><input_port name="by" default="3"/></SubTree>
  </TreeNodesModel>
</root>"""


class Count(aiobt.SyncActionNode):
    ports = (input_port("amount", int),)

    def tick(self) -> NodeStatus:
        bb = self.config.blackboard
        bb.set("@count", bb.get("@count") + self.get_input("amount"))
        return SUCCESS


def make_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Count", Count)
    factory.register_behavior_tree_from_text(XML)
    return factory


@pytest.fixture
def builds(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The tree IDs built from their definitions (not from a plan), in order."""
    built: list[str] = []
    real = aiobt.xml.builder.build_tree

    def counting(registry: Any, tree_id: str, blackboard: Any = None) -> Any:
        built.append(tree_id)
        return real(registry, tree_id, blackboard)

    monkeypatch.setattr(aiobt.factory, "build_tree", counting)
    return built


def describe(tree: aiobt.Tree) -> list[tuple[Any, ...]]:
    """Everything a node was created with, node by node."""
    rows: list[tuple[Any, ...]] = []
    for node in tree.iter_nodes():
        config = node.config
        conditions = node._conditions
        rows.append(
            (
                type(node),
                node.name,
                node.full_path,
                node.uid,
                node.registration_id,
                node._element,
                dict(config.input_ports),
                dict(config.output_ports),
                dict(config.conditions),
                None
                if conditions is None
                else tuple(getattr(conditions, slot) for slot in Conditions.__slots__),
                parent.full_path if (parent := node._parent_node()) is not None else None,
            )
        )
    return rows


def scopes(tree: aiobt.Tree) -> list[tuple[Any, ...]]:
    return [
        (
            info.tree_id,
            info.instance_name,
            info.blackboard.remapping,
            info.blackboard.autoremap,
            info.blackboard.snapshot(),
            [node.full_path for node in info.nodes],
        )
        for info in tree.subtrees
    ]


async def run(tree: aiobt.Tree) -> tuple[NodeStatus, list[dict[str, Any]]]:
    status = await tree.tick_while_running()
    return status, [info.blackboard.snapshot() for info in tree.subtrees]


def test_the_second_tree_comes_from_the_plan(builds: list[str]) -> None:
    factory = make_factory()
    first = factory.create_tree()
    second = factory.create_tree()
    assert builds == ["Main"]
    assert describe(second) == describe(first)
    assert scopes(second) == scopes(first)
    assert {id(n) for n in first.iter_nodes()}.isdisjoint(id(n) for n in second.iter_nodes())
    assert second.subtrees[1].blackboard is not first.subtrees[1].blackboard
    # The plan's trees share the immutable parts of their configs (NodeConfig's docstring).
    count = [n for n in second.iter_nodes() if isinstance(n, Count)][-1]
    twin = [n for n in first.iter_nodes() if isinstance(n, Count)][-1]
    assert count.config.input_ports is twin.config.input_ports
    assert count._conditions is not twin._conditions


def test_a_tick_callback_is_set_on_one_node_of_a_plan() -> None:
    """The trees of a plan share their nodes' condition scripts until a node is given a
    tick callback: that node then has conditions of its own."""
    factory = make_factory()
    factory.create_tree()
    one, other = factory.create_tree(), factory.create_tree()
    node = [n for n in one.iter_nodes() if isinstance(n, Count)][-1]
    twin = [n for n in other.iter_nodes() if isinstance(n, Count)][-1]
    assert node._conditions is twin._conditions  # the plan's, read only

    def pre_tick(node: aiobt.TreeNode) -> NodeStatus | None:
        return None

    node.set_pre_tick_function(pre_tick)
    assert node._conditions is not None and twin._conditions is not None
    assert node._conditions.pre_tick is pre_tick
    assert twin._conditions.pre_tick is None
    assert node._conditions.skip_if is twin._conditions.skip_if is not None
    node.set_pre_tick_function(None)
    assert node._conditions.skip_if is not None  # the scripts stay
    assert describe(one) == describe(other)


async def test_trees_from_a_plan_behave_as_built_ones() -> None:
    factory = make_factory()
    built = factory.create_tree()
    planned = [factory.create_tree() for _ in range(3)]
    expected = await run(built)
    assert expected[0] is SUCCESS
    assert expected[1][0]["count"] == 20 + 30 + 20
    assert expected[1][0]["tail"] == "counted!"
    for tree in planned:
        assert await run(tree) == expected


async def test_a_tree_from_a_plan_runs_in_the_given_blackboard(builds: list[str]) -> None:
    factory = make_factory()
    factory.create_tree()
    outer = aiobt.Blackboard.create()
    tree = factory.create_tree(blackboard=outer)
    assert builds == ["Main"]
    assert tree.root_blackboard() is outer
    await tree.tick_while_running()
    assert outer.get("count") == 70


def test_a_port_clash_with_the_given_blackboard_is_reported_from_a_plan() -> None:
    """The caller's blackboard is checked again: the plan's message is the builder's."""
    factory = make_factory()
    factory.create_tree()

    def clash(factory: aiobt.BehaviorTreeFactory) -> str:
        blackboard = aiobt.Blackboard.create()
        blackboard.create_entry("a", float)
        with pytest.raises(PortError) as caught:
            factory.create_tree(blackboard=blackboard)
        return str(caught.value)

    message = clash(factory)
    assert message == clash(make_factory())  # built from the definition, no plan
    assert message == (
        "line 17, <Count>: The creation of the tree failed because the port [value] was "
        "initially created with type [float] and, later type [int] was used somewhere else."
    )


def test_a_constructor_error_from_a_plan_is_located(builds: list[str]) -> None:
    calls: list[str] = []

    def build(name: str, config: aiobt.NodeConfig) -> aiobt.TreeNode:
        calls.append(name)
        if len(calls) > 1:
            raise ValueError("the robot is gone")
        return AlwaysSuccessNode(name, config)

    factory = aiobt.BehaviorTreeFactory()
    factory.register_builder("Robot", build, AlwaysSuccessNode)
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="Main">\n<Robot name="r"/></BehaviorTree></root>'
    )
    factory.create_tree()
    with pytest.raises(XMLError) as caught:
        factory.create_tree()
    assert builds == ["Main"]
    assert str(caught.value) == 'line 2: <Robot name="r">: the robot is gone'


# -- invalidation -------------------------------------------------------------------------------
def ids(tree: aiobt.Tree) -> list[str]:
    return [node.registration_id for node in tree.iter_nodes()]


def test_registering_a_node_type_remakes_the_plan(builds: list[str]) -> None:
    factory = aiobt.BehaviorTreeFactory()
    text = '<root BTCPP_format="4"><BehaviorTree ID="Main"><Later/></BehaviorTree></root>'
    with pytest.raises(UnknownNodeError):
        factory.create_tree_from_text(text)
    factory.register_node_type("Later", Count)
    assert ids(factory.create_tree_from_text(text)) == ["Later"]
    factory.unregister_builder("Later")
    with pytest.raises(UnknownNodeError) as caught:
        factory.create_tree()
    assert str(caught.value).startswith("line 1: Node not recognized: Later")
    factory.register_simple_action("Unrelated", lambda node: SUCCESS)
    factory.register_simple_action("Later", lambda node: SUCCESS)
    assert ids(factory.create_tree()) == ["Later"]
    assert builds == ["Main", "Main", "Main"]


def test_registering_a_subtree_again_remakes_the_plan(builds: list[str]) -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<BehaviorTree ID="Main"><SubTree ID="Sub"/></BehaviorTree>'
        '<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree></root>'
    )
    assert ids(factory.create_tree())[-1] == "AlwaysSuccess"
    assert ids(factory.create_tree())[-1] == "AlwaysSuccess"
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="Sub"><AlwaysFailure/></BehaviorTree></root>'
    )
    assert ids(factory.create_tree())[-1] == "AlwaysFailure"
    assert builds == ["Main", "Main"]


def test_a_new_subtree_model_remakes_the_plan() -> None:
    factory = make_factory()
    factory.create_tree()
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4"><TreeNodesModel><SubTree ID="Tail">'
        '<input_port name="mandatory"/></SubTree></TreeNodesModel></root>'
    )
    factory.create_tree()  # _autoremap: a mandatory port is fine
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4"><TreeNodesModel><SubTree ID="Step">'
        '<input_port name="other"/></SubTree></TreeNodesModel></root>'
    )
    with pytest.raises(XMLError, match="mandatory port called \\[other\\]"):
        factory.create_tree()


def test_substitution_rules_remake_the_plan() -> None:
    factory = make_factory()
    assert "AlwaysFailure" in ids(factory.create_tree())
    factory.add_substitution_rule("AlwaysFailure", "AlwaysSuccess")
    assert "AlwaysFailure" not in ids(factory.create_tree())
    factory.clear_substitution_rules()
    assert "AlwaysFailure" in ids(factory.create_tree())


class Shade(enum.IntEnum):
    DARK = 1


class Color(aiobt.SyncActionNode):
    ports = (input_port("color", Shade),)

    def tick(self) -> NodeStatus:
        self.config.blackboard.set("seen", self.get_input("color"))
        return SUCCESS


async def test_a_scripting_enum_remakes_the_plan() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Color", Color)
    text = (
        '<root BTCPP_format="4"><BehaviorTree ID="Main"><Color color="LIGHT"/>'
        "</BehaviorTree></root>"
    )
    with pytest.raises(PortError):
        factory.create_tree_from_text(text)
    factory.register_scripting_enum("LIGHT", 1)
    tree = factory.create_tree_from_text(text)
    await tree.tick_while_running()
    assert tree.root_blackboard().get("seen") is Shade.DARK


class Point:
    def __init__(self, text: str) -> None:
        self.text = text


class Where(aiobt.SyncActionNode):
    ports = (input_port("at", Point),)


def test_a_new_converter_remakes_the_plan(builds: list[str]) -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Where", Where)
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="Main"><Where at="1;2"/></BehaviorTree></root>'
    )
    aiobt.register_converter(Point, lambda text: Point("first " + text))
    assert factory.create_tree().root_node.get_input("at").text == "first 1;2"
    aiobt.register_converter(Point, lambda text: Point("second " + text))
    assert factory.create_tree().root_node.get_input("at").text == "second 1;2"
    assert builds == ["Main", "Main"]


# -- texts seen before --------------------------------------------------------------------------
def test_a_text_seen_before_is_neither_parsed_nor_checked_again(
    monkeypatch: pytest.MonkeyPatch, builds: list[str]
) -> None:
    calls: list[str] = []
    for name in ("read_text", "check_document"):
        real: Callable[..., Any] = getattr(aiobt.factory, name)

        def counting(
            *args: Any, _real: Callable[..., Any] = real, _name: str = name, **kwargs: Any
        ) -> Any:
            calls.append(_name)
            return _real(*args, **kwargs)

        monkeypatch.setattr(aiobt.factory, name, counting)
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Count", Count)
    for _ in range(3):
        factory.create_tree_from_text(XML)
    assert calls == ["read_text", "check_document"]
    assert builds == ["Main"]
    factory.register_simple_action("New", lambda node: SUCCESS)
    factory.create_tree_from_text(XML)
    assert calls == ["read_text", "check_document", "check_document"]
    assert builds == ["Main", "Main"]


def test_two_texts_taking_turns_keep_their_plans(builds: list[str]) -> None:
    factory = aiobt.BehaviorTreeFactory()
    texts = [
        f'<root BTCPP_format="4"><BehaviorTree ID="Main"><{leaf}/></BehaviorTree></root>'
        for leaf in ("AlwaysSuccess", "AlwaysFailure")
    ]
    for _ in range(3):
        assert [ids(factory.create_tree_from_text(text)) for text in texts] == [
            ["AlwaysSuccess"],
            ["AlwaysFailure"],
        ]
    assert builds == ["Main", "Main"]


def test_errors_are_the_same_every_time() -> None:
    factory = aiobt.BehaviorTreeFactory()
    text = (
        '<root BTCPP_format="4"><BehaviorTree ID="Main">\n'
        '<Sequence>\n  <AlwaysSuccess _skipIf="a +"/></Sequence></BehaviorTree></root>'
    )
    messages = []
    for _ in range(2):
        with pytest.raises(aiobt.errors.ScriptSyntaxError) as caught:
            factory.create_tree_from_text(text)
        messages.append(str(caught.value))
    assert messages[0] == messages[1]
    assert messages[0].startswith('line 3, <AlwaysSuccess> _skipIf="a +"')


# -- bounds -------------------------------------------------------------------------------------
def plans(factory: aiobt.BehaviorTreeFactory) -> Iterator[TreePlan]:
    return (plan for plan, _ in factory._plans.values())


def test_the_plans_are_bounded_in_number() -> None:
    factory = aiobt.BehaviorTreeFactory()
    for index in range(aiobt.factory.PLAN_CACHE_SIZE + 10):
        factory.register_behavior_tree_from_text(
            f'<root BTCPP_format="4"><BehaviorTree ID="T{index}"><AlwaysSuccess/>'
            "</BehaviorTree></root>"
        )
        factory.create_tree(f"T{index}")
    kept = sorted(plan.tree_id for plan in plans(factory))
    assert len(kept) == aiobt.factory.PLAN_CACHE_SIZE
    assert "T0" not in kept and f"T{aiobt.factory.PLAN_CACHE_SIZE + 9}" in kept


def test_the_plans_are_bounded_in_nodes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(aiobt.factory, "PLAN_CACHE_NODES", 10)
    factory = aiobt.BehaviorTreeFactory()
    leaves = "<AlwaysSuccess/>" * 5
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4">'
        f'<BehaviorTree ID="Six"><Sequence>{leaves}</Sequence></BehaviorTree>'
        f'<BehaviorTree ID="Big"><Sequence>{leaves * 2}</Sequence></BehaviorTree></root>'
    )
    factory.create_tree("Six")
    factory.create_tree("Big")  # 11 nodes: never kept
    assert [plan.tree_id for plan in plans(factory)] == ["Six"]
    factory.create_tree("Six")
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4">'
        f'<BehaviorTree ID="Five"><Sequence>{"<AlwaysSuccess/>" * 4}</Sequence></BehaviorTree>'
        "</root>"
    )
    factory.create_tree("Five")  # 6 + 5 > 10: the older one goes
    assert [plan.tree_id for plan in plans(factory)] == ["Five"]
