"""Tree plans replay what the constructors of aiobt's own node classes do (a copy of the
state the constructor gave the first tree's node, aiobt/xml/plan.py ``node_template``): a
node from a plan must be the node its constructor makes, attribute by attribute, for every
built-in; a constructor of the user's runs again for every tree, as in BT.CPP."""

from __future__ import annotations

import enum
import gc
import types
import weakref
from collections.abc import Iterator
from typing import Any, ClassVar

import pytest

import aiobt
from aiobt._context import TreeContext
from aiobt.blackboard import Blackboard
from aiobt.nodes.builtins import BUILTIN_NODES, REQUIRED_PORTS
from aiobt.nodes.tree_node import Conditions, SharedConditions
from aiobt.status import NodeType
from aiobt.xml.model import NodeElement
from aiobt.xml.plan import TreePlan

#: Port values: blackboard pointers, and literals (constructors cache some of them).
POINTERS: dict[str, str] = {"if": "true", "code": "x == 1"}
LITERALS: dict[str, str] = {
    **POINTERS,
    "num_cycles": "2",
    "num_attempts": "3",
    "msec": "10",
    "delay_msec": "10",
    "value": "v",
    "key": "k",
    "output_key": "out",
}
QUEUES = {"LoopInt": "1;2", "LoopBool": "true;false", "LoopDouble": "1.5", "LoopString": "a;b"}


def port_value(registration_id: str, port: str, values: dict[str, str]) -> str:
    if port == "queue":
        return QUEUES.get(registration_id, "{q}")
    return values.get(port, "{k_" + port + "}")


def every_builtin(values: dict[str, str], root: str = "<Sequence>") -> str:
    """A tree with one node of every built-in ID under ``root``."""
    tag = root[1:-1].split()[0]
    parts = []
    for registration_id, node_class in BUILTIN_NODES.items():
        if registration_id == "SubTree":
            continue
        ports = " ".join(
            f'{port}="{port_value(registration_id, port, values)}"'
            for port in REQUIRED_PORTS.get(registration_id, ())
        )
        children = {
            NodeType.CONTROL: "<AlwaysSuccess/><AlwaysFailure/>",
            NodeType.DECORATOR: "<AlwaysSuccess/>",
        }.get(node_class.node_type, "")
        if registration_id.startswith("Switch"):  # Switch<N>: N cases and the default
            children += "<AlwaysSuccess/>" * (int(registration_id[6:]) - 1)
        parts.append(f"<{registration_id} {ports}>{children}</{registration_id}>")
    return (
        '<root BTCPP_format="4" main_tree_to_execute="All"><BehaviorTree ID="All">'
        + root
        + "".join(parts)
        + f'<SubTree ID="Inner" x="{{x}}" _skipIf="false"/></{tag}></BehaviorTree>'
        '<BehaviorTree ID="Inner"><Script code="x := 2" _post="y := 1"/></BehaviorTree></root>'
    )


def normal(value: Any, depth: int = 0) -> Any:
    """``value`` with object identities taken out: what two equal trees have in common."""
    if isinstance(value, aiobt.TreeNode):
        return ("node", value.full_path)
    if isinstance(value, Blackboard):
        return "blackboard"
    if isinstance(value, TreeContext):
        return "context"
    if isinstance(value, enum.Enum):
        return value
    if isinstance(value, weakref.ref):  # a node's link to its parent
        return ("weak", normal(value(), depth))
    if isinstance(value, types.MethodType):  # a callback bound once per node
        return ("bound", normal(value.__self__, depth), value.__func__)
    if isinstance(value, Conditions):  # a plan's trees share SharedConditions (read only)
        return ("conditions", state(value, depth))
    if isinstance(value, aiobt.NodeConfig):  # a plan's config also holds the resolved ports
        return [item for item in state(value, depth) if item[0] != "resolved_ports"]
    if isinstance(value, list | tuple):
        return [normal(item, depth) for item in value]
    if isinstance(value, dict):
        return {key: normal(item, depth) for key, item in value.items()}
    if depth < 2 and (hasattr(value, "__dict__") or hasattr(value, "__slots__")):
        if callable(value):
            return value  # functions: the same compiled script or registered function
        return (type(value), state(value, depth + 1))
    return value


def state(obj: Any, depth: int = 0) -> list[tuple[str, Any]]:
    """Every attribute of ``obj``, in the order they were set."""
    if hasattr(obj, "__dict__"):
        items = list(vars(obj).items())
    else:
        slots = [slot for cls in type(obj).__mro__ for slot in vars(cls).get("__slots__", ())]
        items = [(slot, getattr(obj, slot, None)) for slot in slots]
    return [(name, normal(value, depth)) for name, value in items]


def plans(factory: aiobt.BehaviorTreeFactory) -> Iterator[TreePlan]:
    return (plan for plan, _ in factory._plans.values())


def nodes(tree: aiobt.Tree) -> list[tuple[type, list[tuple[str, Any]]]]:
    return [(type(node), state(node)) for node in tree.iter_nodes()]


#: The resolved ports: a plan's trees share them (read only).
SHARED = ("_port_info", "_inputs", "_outputs")
#: Values nodes never change (a compiled script or registered function, the XML element).
SHAREABLE = (
    str,
    int,
    float,
    enum.Enum,
    type(None),
    tuple,
    types.FunctionType,
    NodeElement,
    SharedConditions,
)


@pytest.mark.parametrize("values", [POINTERS, LITERALS], ids=["pointers", "literals"])
def test_every_builtin_from_a_plan_is_what_its_constructor_makes(values: dict[str, str]) -> None:
    text = every_builtin(values)
    factory = aiobt.BehaviorTreeFactory()
    built = factory.create_tree_from_text(text)
    # The plan's first tree runs the constructors (and gives the templates), the next ones
    # are copies of the templates.
    planned = [factory.create_tree_from_text(text) for _ in range(3)]
    assert all(nodes(tree) == nodes(built) for tree in planned)
    for tree in planned:  # a callback bound once per node is bound to that node, not a twin
        for node in tree.iter_nodes():
            for name, value in state(node):
                if isinstance(value, types.MethodType):
                    assert value.__self__ is node, (node.full_path, name)
    assert not all(template is None for template in next(plans(factory)).templates)
    _, copied, again = planned
    assert {type(node) for node in built.iter_nodes()} == set(BUILTIN_NODES.values())
    first = list(built.iter_nodes())
    for node, twin in zip(copied.iter_nodes(), again.iter_nodes(), strict=True):
        assert node is not twin and node.config is not twin.config
        for (name, value), (_, other) in zip(vars(node).items(), vars(twin).items(), strict=True):
            if name not in SHARED and not isinstance(value, SHAREABLE):
                assert value is not other, (node.full_path, name)  # an object of its own
    assert first[0].config.blackboard is built.root_blackboard()


async def test_trees_from_templates_run_as_built_ones() -> None:
    """Every built-in is ticked: a template must leave no state shared between trees."""
    text = every_builtin(LITERALS, '<ParallelAll max_failures="40">')
    factory = aiobt.BehaviorTreeFactory()
    results = []
    for _ in range(4):
        tree = factory.create_tree_from_text(text)
        tree.root_blackboard().set("k_entry", 1)
        tree.root_blackboard().set("x", 1)
        async with tree:
            status = await tree.tick_once()
            results.append((status, [(n.full_path, n.status) for n in tree.iter_nodes()]))
    assert results[1:] == results[:1] * 3
    assert any(status is aiobt.NodeStatus.RUNNING for _, status in results[0][1])


def inline(node: aiobt.TreeNode) -> bool:
    """Whether the collector sees ``node``'s attributes themselves (its values are inline)
    rather than a ``__dict__`` of its own; asked without reading ``__dict__``."""
    return any(referent is node.config for referent in gc.get_referents(node))


def test_nodes_from_templates_keep_their_attributes_as_constructed_ones() -> None:
    """A node given a whole ``__dict__`` reads its attributes slower than one whose
    constructor set them: the ticks of a tree from a plan must not pay for that."""
    text = every_builtin(LITERALS)
    factory = aiobt.BehaviorTreeFactory()
    trees = [factory.create_tree_from_text(text) for _ in range(3)]
    layouts = [[inline(node) for node in tree.iter_nodes()] for tree in trees]
    assert layouts[1] == layouts[0] and layouts[2] == layouts[0]


class Counted(aiobt.SyncActionNode):
    """A user's constructor: BT.CPP calls it for every tree, so does aiobt."""

    made: ClassVar[list[str]] = []

    def __init__(self, name: str, config: aiobt.NodeConfig) -> None:
        super().__init__(name, config)
        Counted.made.append(config.path)

    def tick(self) -> aiobt.NodeStatus:
        return aiobt.NodeStatus.SUCCESS


class Inherited(aiobt.SyncActionNode):
    """A user's class without a constructor of its own: aiobt's constructor is replayed."""

    def tick(self) -> aiobt.NodeStatus:
        return aiobt.NodeStatus.SUCCESS


def test_a_users_constructor_runs_for_every_tree() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Counted", Counted)
    factory.register_node_type("Inherited", Inherited)
    factory.register_builder("Built", lambda name, config: Counted(name, config), Counted)
    text = (
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
        "<Counted/><Built/><Inherited/></Sequence></BehaviorTree></root>"
    )
    Counted.made.clear()
    trees = [factory.create_tree_from_text(text) for _ in range(4)]
    assert Counted.made == ["Counted::2", "Built::3"] * 4
    assert [nodes(tree) for tree in trees[1:]] == [nodes(trees[0])] * 3
    templates = next(plans(factory)).templates
    assert [template is not None for template in templates] == [True, False, False, True]
