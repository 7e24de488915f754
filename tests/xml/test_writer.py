"""write_tree_to_xml and write_tree_nodes_model_xml against what BT.CPP 4.10 wrote for the
probe tree (tests/data/golden/btcpp-4.10/), and the type-name table."""

from __future__ import annotations

import enum
import sys
from typing import Any

import pytest

import aiobt
from aiobt import NodeStatus, input_port, output_port
from aiobt.ports import PortDirection, PortInfo, bidirectional_port
from aiobt.testing import wrap_main
from aiobt.xml.writer import cpp_type_name, default_value_string
from tests.golden import canonical_xml, golden, probe_factory, probe_tree


def _same_lines(ours: str, theirs: str) -> None:
    """The same lines (formatting, escaping, indentation), whatever the order of the ports."""
    assert sorted(ours.splitlines()) == sorted(theirs.splitlines())
    assert ours.endswith("</root>\n") and theirs.endswith("</root>\n")


def test_full_tree_matches_btcpp() -> None:
    ours = aiobt.write_tree_to_xml(probe_tree(), add_metadata=True, add_builtin_models=True)
    theirs = golden("groot_fulltree.xml")
    assert canonical_xml(ours) == canonical_xml(theirs)
    _same_lines(ours, theirs)


def test_plain_tree_matches_btcpp_and_its_trees_byte_for_byte() -> None:
    """Before the models (where BT.CPP's port order is arbitrary) the text is BT.CPP's."""
    ours = aiobt.write_tree_to_xml(probe_tree(), False, False)
    theirs = golden("tree_plain.xml")
    assert canonical_xml(ours) == canonical_xml(theirs)
    _same_lines(ours, theirs)
    cut = "    <TreeNodesModel>"
    assert ours.split(cut)[0] == theirs.split(cut)[0]


@pytest.mark.parametrize(
    ("include_builtin", "name"), [(False, "models_custom.xml"), (True, "models_builtin.xml")]
)
def test_node_models_match_btcpp(include_builtin: bool, name: str) -> None:
    ours = probe_factory().write_tree_nodes_model_xml(include_builtin)
    assert canonical_xml(ours) == canonical_xml(golden(name))
    _same_lines(ours, golden(name))
    assert ours == aiobt.write_tree_nodes_model_xml(probe_factory(), include_builtin)


def test_models_are_sorted_by_id_and_builtins_excluded_by_default() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Zeta", lambda node: True)
    factory.register_simple_action("Alpha", lambda node: True)
    assert factory.write_tree_nodes_model_xml() == (
        '<root BTCPP_format="4">\n'
        "    <TreeNodesModel>\n"
        '        <Action ID="Alpha"/>\n'
        '        <Action ID="Zeta"/>\n'
        "    </TreeNodesModel>\n"
        "</root>\n"
    )


def test_empty_palette_is_an_empty_element() -> None:
    assert aiobt.BehaviorTreeFactory().write_tree_nodes_model_xml() == (
        '<root BTCPP_format="4">\n    <TreeNodesModel/>\n</root>\n'
    )


def test_tree_models_are_the_registrations_when_the_tree_was_created() -> None:
    """Like BT.CPP's Tree::manifests: every registered type, used or not, as it was then."""
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Used", lambda node: True)
    factory.register_simple_action("Unused", lambda node: True)
    tree = factory.create_tree_from_text(wrap_main("<Used/>"))
    factory.register_simple_action("Later", lambda node: True)
    text = aiobt.write_tree_to_xml(tree, add_builtin_models=False)
    assert '<Action ID="Unused"/>' in text
    assert "Later" not in text


def test_escaping_of_attributes_and_descriptions() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action(
        "Act", lambda node: True, [input_port("p", str, description="a < b & c > d \"'")]
    )
    tree = factory.create_tree_from_text(
        wrap_main("""<Act name="x&amp;&lt;&gt;&quot;&apos;" p="1 &lt; 2"/>""")
    )
    text = aiobt.write_tree_to_xml(tree, False, False)
    assert '<Act name="x&amp;&lt;&gt;&quot;&apos;" p="1 &lt; 2"/>' in text
    models = factory.write_tree_nodes_model_xml()
    assert (
        '<input_port name="p" type="std::string">a &lt; b &amp; c &gt; d "\'</input_port>' in models
    )


def test_subtree_node_writes_its_id_ports_as_written_and_conditions() -> None:
    """BT.CPP writes a SubTree's ID, not its name, keeps {=} as written, drops _autoremap."""
    xml = (
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<BehaviorTree ID="Main"><SubTree ID="Sub" name="s" x="{=}" y="7" _autoremap="true"'
        ' _skipIf="false" _post="a:=1"/></BehaviorTree>'
        '<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree></root>'
    )
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    assert aiobt.write_tree_to_xml(tree, True, False) == (
        '<root BTCPP_format="4">\n'
        '    <BehaviorTree ID="Main" _fullpath="">\n'
        '        <SubTree ID="Sub" _fullpath="s" _uid="1" x="{=}" y="7" _skipIf="false"'
        ' _post="a:=1"/>\n'
        "    </BehaviorTree>\n"
        '    <BehaviorTree ID="Sub" _fullpath="s">\n'
        '        <AlwaysSuccess name="AlwaysSuccess" _uid="2"/>\n'
        "    </BehaviorTree>\n"
        "    <TreeNodesModel/>\n"
        "</root>\n"
    )


def test_default_port_values_are_written_as_btcpp_does() -> None:
    """Defaults fill the inputs the XML leaves out; outputs only when they name an entry."""
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action(
        "Act",
        lambda node: True,
        [
            input_port("n", int, 3),
            input_port("r", float, 0.5),
            input_port("b", bool, False),
            input_port("s", str, "{key}"),
            output_port("o", int, "{out}"),
            output_port("given", int),
        ],
    )
    tree = factory.create_tree_from_text(wrap_main('<Act n="9" given="{g}"/>'))
    text = aiobt.write_tree_to_xml(tree, False, False)
    assert '<Act name="Act" n="9" s="{key}" r="0.500000" b="false" given="{g}" o="{out}"/>' in text


def test_conditions_are_written_in_btcpp_order() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main(
            '<AlwaysSuccess _post="p:=1" _onSuccess="s:=1" _while="true" _onHalted="h:=1"'
            ' _skipIf="false" _onFailure="f:=1" _successIf="false" _failureIf="false"/>'
        )
    )
    text = aiobt.write_tree_to_xml(tree, False, False)
    assert (
        '<AlwaysSuccess name="AlwaysSuccess" _failureIf="false" _successIf="false"'
        ' _skipIf="false" _while="true" _onHalted="h:=1" _onFailure="f:=1" _onSuccess="s:=1"'
        ' _post="p:=1"/>'
    ) in text


def test_deep_tree_is_written_without_recursion() -> None:
    depth = 900
    body = "<Inverter>" * depth + "<AlwaysFailure/>" + "</Inverter>" * depth
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main(body))
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(200)  # far below the depth: a recursive writer would fail
    try:
        lines = aiobt.write_tree_to_xml(tree, True, False).splitlines()
    finally:
        sys.setrecursionlimit(limit)
    leaf = '<AlwaysFailure name="AlwaysFailure" _uid="901"/>'
    assert lines[2 + depth] == " " * 4 * (depth + 2) + leaf


class Color(enum.IntEnum):
    RED = 1
    BLUE = 2


class Custom:
    pass


@pytest.mark.parametrize(
    ("declared", "name"),
    [
        (None, "BT::AnyTypeAllowed"),
        (object, "BT::AnyTypeAllowed"),
        (Any, "BT::AnyTypeAllowed"),
        (bool, "bool"),
        (int, "int"),
        (float, "double"),
        (str, "std::string"),
        (NodeStatus, "BT::NodeStatus"),
        (list[int], "std::vector<int, std::allocator<int> >"),
        (list[float], "std::vector<double, std::allocator<double> >"),
        (list[bool], "std::vector<bool, std::allocator<bool> >"),
        (
            list[str],
            "std::vector<std::__cxx11::basic_string<char, std::char_traits<char>, "
            "std::allocator<char> >, std::allocator<std::__cxx11::basic_string<char, "
            "std::char_traits<char>, std::allocator<char> > > >",
        ),
        (Color, "Color"),
        (Custom, "Custom"),
    ],
)
def test_cpp_type_names(declared: object, name: str) -> None:
    assert cpp_type_name(PortInfo("p", PortDirection.INPUT, declared)) == name


def test_type_name_of_a_port_overrides_the_table() -> None:
    port = bidirectional_port("msec", int, type_name="unsigned int")
    assert cpp_type_name(port) == "unsigned int"


@pytest.mark.parametrize(
    ("value", "text"),
    [
        ("abc", "abc"),
        ("", ""),
        (True, "true"),
        (False, "false"),
        (NodeStatus.SUCCESS, "SUCCESS"),
        (Color.BLUE, "BLUE"),
        (-1, "-1"),
        (0.25, "0.250000"),
        (1e-7, "0.000000"),
        ([1, 2], "[1,2]"),
        (Custom(), None),
    ],
)
def test_default_value_strings(value: object, text: str | None) -> None:
    assert default_value_string(value) == text
