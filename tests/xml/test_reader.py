"""Tests of aiobt.xml.reader: BT.CPP 4 XML text and files -> the plain model."""

from __future__ import annotations

import os
import pickle
import re
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from types import FrameType

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aiobt.errors import LoadWarning, XMLError
from aiobt.xml import (
    DEFAULT_LIMITS,
    Document,
    NodeElement,
    ReaderLimits,
    TreeDefinition,
    read_file,
    read_text,
)
from tests.parse_guard import refused_before_parsing

DATA = Path(__file__).resolve().parent.parent / "data" / "xml"
INCLUDES = DATA / "includes"


def wrap(body: str, *, root_attrs: str = 'BTCPP_format="4"') -> str:
    """A document whose <root> holds *body* as written (no newline before it)."""
    return f"<root {root_attrs}>{body}</root>"


def main(node: str) -> str:
    """A one-tree document: <BehaviorTree ID="Main"> around *node*, all on line 1."""
    return wrap(f'<BehaviorTree ID="Main">{node}</BehaviorTree>')


def tree_root(xml: str) -> NodeElement:
    return read_text(xml).trees[0].root


def raises_xml(fragment: str) -> AbstractContextManager[pytest.ExceptionInfo[XMLError]]:
    """``pytest.raises(XMLError)`` whose message contains *fragment* literally."""
    return pytest.raises(XMLError, match=re.escape(fragment))


# --------------------------------------------------------------------------------------------
# Node elements: compact and explicit forms


class TestNodeElements:
    def test_compact_element(self) -> None:
        node = tree_root(main('<OpenDoor name="d" door="{door}" _skipIf="x"/>'))
        assert node.tag == "OpenDoor"
        assert node.node_id == "OpenDoor"
        assert node.explicit is False
        assert node.subtree_id is None
        assert node.attributes == (("name", "d"), ("door", "{door}"), ("_skipIf", "x"))
        assert node.children == ()
        assert node.filename is None
        assert node.line == 1

    @pytest.mark.parametrize("family", ["Action", "Condition", "Control", "Decorator"])
    def test_explicit_element_takes_its_id_and_drops_it_from_attributes(self, family: str) -> None:
        node = tree_root(main(f'<{family} name="n" ID="Custom" a="1"/>'))
        assert (node.tag, node.node_id, node.explicit) == (family, "Custom", True)
        assert node.subtree_id is None
        assert node.attributes == (("name", "n"), ("a", "1"))

    def test_subtree_element(self) -> None:
        node = tree_root(main('<SubTree ID="Other" x="{y}" _autoremap="true"/>'))
        assert node.tag == "SubTree"
        assert node.node_id == "SubTree"
        assert node.subtree_id == "Other"
        assert node.explicit is False
        assert node.is_subtree
        assert node.attributes == (("x", "{y}"), ("_autoremap", "true"))
        assert node.instance_name == "Other"

    def test_children_in_document_order(self) -> None:
        node = tree_root(main("<Sequence><A/><Fallback><B/><C/></Fallback><D/></Sequence>"))
        assert [child.tag for child in node.children] == ["A", "Fallback", "D"]
        assert [n.tag for n in node.iter_nodes()] == ["Sequence", "A", "Fallback", "B", "C", "D"]

    def test_attribute_values_are_entity_decoded(self) -> None:
        node = tree_root(main('<Script code="a:=&apos;x&apos; &amp;&amp; b &lt; 3 &#10;c"/>'))
        assert node.get("code") == "a:='x' && b < 3 \nc"

    def test_literal_newlines_in_attribute_values_become_spaces(self) -> None:
        """XML attribute-value normalisation; write &#10; to keep a newline."""
        node = tree_root(main('<Script code="a:=1\nb:=2\tc:=3"/>'))
        assert node.get("code") == "a:=1 b:=2 c:=3"

    def test_text_and_comments_inside_nodes_are_ignored(self) -> None:
        node = tree_root(
            main("<Sequence>text<!-- c --><A/><?pi x?>tail<![CDATA[<B/>]]></Sequence>")
        )
        assert [child.tag for child in node.children] == ["A"]

    def test_helpers(self) -> None:
        node = tree_root(main('<Action ID="Open" name="door 1" x="1"/>'))
        assert node.attrs() == {"name": "door 1", "x": "1"}
        assert node.get("x") == "1"
        assert node.get("missing") is None
        assert node.get("missing", "d") == "d"
        assert node.name == "door 1"
        assert node.instance_name == "door 1"
        assert node.describe() == '<Action ID="Open" name="door 1">'
        assert node.location == "line 1"
        error = node.error("boom")
        assert isinstance(error, XMLError)
        assert str(error) == "line 1: boom"

    @pytest.mark.parametrize(
        ("node", "instance_name"),
        [
            ("<Sequence><A/></Sequence>", "Sequence"),
            ('<Action ID="Open"/>', "Open"),
            ('<SubTree ID="S"/>', "S"),
            ('<A name=""/>', ""),
        ],
    )
    def test_instance_name_defaults(self, node: str, instance_name: str) -> None:
        assert tree_root(main(node)).instance_name == instance_name

    def test_identity_equality_and_shallow_repr(self) -> None:
        one = tree_root(main("<Sequence><A/><B/></Sequence>"))
        two = tree_root(main("<Sequence><A/><B/></Sequence>"))
        assert one != two
        assert one == one
        assert len({one, two, one}) == 2
        assert repr(one) == "NodeElement(tag='Sequence', node_id='Sequence', line=1, children=2)"

    def test_namespaced_names_are_kept_as_written(self) -> None:
        node = tree_root(
            wrap(
                '<BehaviorTree ID="Main"><A xmlns:p="urn:p" p:x="1" xml:lang="en"/></BehaviorTree>'
            )
        )
        assert node.attributes == (("p:x", "1"), ("xml:lang", "en"))

    def test_prefixed_element_name_is_refused_as_model_name(self) -> None:
        with raises_xml("Model name 'p:A' contains forbidden character ':'"):
            read_text(wrap('<BehaviorTree ID="Main"><p:A xmlns:p="urn:p"/></BehaviorTree>'))


# --------------------------------------------------------------------------------------------
# Structural errors, each with its message fragment and line


ERRORS: list[tuple[str, str, int | None]] = [
    # (document, message fragment, line)
    ("<tree/>", "The XML must have a root node called <root> (found <tree>)", 1),
    ("<Root/>", "The XML must have a root node called <root>", 1),
    (
        wrap('<BehaviorTree ID="T"/>'),
        "The tag <BehaviorTree> with ID 'T' must have exactly 1 child (found 0)",
        1,
    ),
    (
        wrap('<BehaviorTree ID="T"><A/>\n<B/></BehaviorTree>'),
        "The tag <BehaviorTree> with ID 'T' must have exactly 1 child (found 2)",
        1,
    ),
    (
        wrap('<BehaviorTree ID="T"><A/></BehaviorTree>\n<BehaviorTree><B/></BehaviorTree>'),
        "The tag <BehaviorTree> must have the attribute [ID]",
        2,
    ),
    (
        wrap("<TreeNodesModel/>\n<BehaviorTree><B/></BehaviorTree>"),
        "The tag <BehaviorTree> must have the attribute [ID]",
        2,
    ),
    (
        wrap('<BehaviorTree ID="T"><A/></BehaviorTree><TreeNodesModel/>\n<TreeNodesModel/>'),
        "Only a single node <TreeNodesModel> is supported",
        2,
    ),
    (
        wrap('<BehaviorTree ID="T"><A/></BehaviorTree><TreeNodesModel/>\n<Action/>'),
        "The attribute [ID] is mandatory in <Action>",
        2,
    ),
    (main("<Sequence>\n<Action/></Sequence>"), "The tag <Action> must have the attribute [ID]", 2),
    (main('<Condition ID=""/>'), "The tag <Condition> must have the attribute [ID]", 1),
    (main("<Control><A/></Control>"), "The tag <Control> must have the attribute [ID]", 1),
    (main("<Decorator><A/></Decorator>"), "The tag <Decorator> must have the attribute [ID]", 1),
    (main("<SubTree/>"), "The tag <SubTree> must have the attribute [ID]", 1),
    (
        main('<SubTree ID="S">\n<A/></SubTree>'),
        "<SubTree> with ID 'S' should not have any child",
        1,
    ),
    (
        main('<Sequence>\n<AlwaysSuccess ID="X"/></Sequence>'),
        'Attribute [ID] is not allowed in <AlwaysSuccess> (found ID="X")',
        2,
    ),
    (
        wrap('<BehaviorTree ID="T"><A/></BehaviorTree><BehaviorTree ID="T">\n<B/></BehaviorTree>'),
        "Duplicate BehaviorTree ID 'T': already defined at File \"doc.xml\", line 1",
        1,
    ),
    ('<root BTCPP_format="3"/>', 'Unsupported BTCPP_format="3": aiobt reads only format "4"', 1),
    ('<root BTCPP_format="4.0"/>', 'Unsupported BTCPP_format="4.0"', 1),
    (wrap("<include/>"), "Invalid <include> tag: missing 'path' attribute", 1),
    (wrap('<include path=" "/>'), "Invalid <include> tag: empty 'path' attribute", 1),
    (
        wrap('<include path="x.xml" ros_pkg="pkg"/>'),
        "Using attribute [ros_pkg] in <include>, but aiobt has no ROS support",
        1,
    ),
]


@pytest.mark.parametrize(("xml", "fragment", "line"), ERRORS)
def test_structural_errors(xml: str, fragment: str, line: int | None) -> None:
    with raises_xml(fragment) as info:
        read_text(xml, filename="doc.xml", base_dir=DATA)
    assert info.value.filename == "doc.xml"
    assert info.value.line == line
    assert str(info.value).startswith(f'File "doc.xml", line {line}: ')


NAME_ERRORS: list[tuple[str, str]] = [
    # model names: BehaviorTree IDs, SubTree IDs, compact element names (BT.CPP 4.9+);
    # spaces in tree IDs are allowed with a warning (tests/xml/test_real_world.py)
    (
        wrap('<BehaviorTree ID="A b|c"><X/></BehaviorTree>'),
        "Model name 'A b|c' contains forbidden character '|'",
    ),
    (wrap('<BehaviorTree ID="  "><X/></BehaviorTree>'), "Model/Node type name cannot be empty"),
    (
        wrap('<BehaviorTree ID="a.b"><X/></BehaviorTree>'),
        "Model name 'a.b' contains forbidden character '.'",
    ),
    (
        wrap('<BehaviorTree ID="a/b"><X/></BehaviorTree>'),
        "Model name 'a/b' contains forbidden character '/'",
    ),
    (
        wrap('<BehaviorTree ID="a&#127;"><X/></BehaviorTree>'),
        "contains forbidden character control character (ASCII 127)",
    ),
    (
        wrap('<BehaviorTree ID="a&#9;b"><X/></BehaviorTree>'),
        "contains forbidden character control character (ASCII 9)",
    ),
    (
        wrap('<BehaviorTree ID="Root"><X/></BehaviorTree>'),
        "'Root' is a reserved name and cannot be used as a node type or tree ID",
    ),
    (
        wrap('<BehaviorTree ID="root"><X/></BehaviorTree>'),
        "'root' is a reserved name",
    ),
    (main('<SubTree ID="x:y"/>'), "Model name 'x:y' contains forbidden character ':'"),
    (main('<SubTree ID="a*"/>'), "Model name 'a*' contains forbidden character '*'"),
    (main("<My.Node/>"), "Model name 'My.Node' contains forbidden character '.'"),
    (main("<root/>"), "'root' is a reserved name"),
    # instance names: only control characters are refused (XML 1.0 itself refuses most)
    (
        main('<A name="a&#127;b"/>'),
        "Instance name 'a\\x7fb' contains invalid control character (ASCII 127)",
    ),
]


@pytest.mark.parametrize(("xml", "fragment"), NAME_ERRORS)
def test_name_validation(xml: str, fragment: str) -> None:
    with raises_xml(fragment) as info:
        read_text(xml)
    assert info.value.line == 1


@pytest.mark.parametrize(
    "name",
    ["my node", "a.b", "x/y:z", "tab\there", "new\nline", "émoji ✓", "Log"],
)
def test_instance_names_that_are_fine(name: str) -> None:
    escaped = name.replace("\t", "&#9;").replace("\n", "&#10;")
    assert tree_root(main(f'<A name="{escaped}"/>')).name == name


@pytest.mark.parametrize("tree_id", ["Main_2", "Ünïcode", "a-b", "x1"])
def test_model_names_that_are_fine(tree_id: str) -> None:
    doc = read_text(wrap(f'<BehaviorTree ID="{tree_id}"><A/></BehaviorTree>'))
    assert doc.tree_ids == (tree_id,)


def test_explicit_ids_are_not_checked_as_model_names() -> None:
    """As in BT.CPP, a bad explicit ID is the builder's "Node not recognized" error."""
    assert tree_root(main('<Action ID="not a name"/>')).node_id == "not a name"


# --------------------------------------------------------------------------------------------
# Trees, main tree, format


class TestTrees:
    def test_several_trees_in_document_order(self) -> None:
        doc = read_text(
            wrap(
                '\n<BehaviorTree ID="A"><X/></BehaviorTree>'
                '\n<BehaviorTree ID="B"><Y/></BehaviorTree>'
                '\n<BehaviorTree ID="C"><Z/></BehaviorTree>',
                root_attrs='BTCPP_format="4" main_tree_to_execute="B"',
            ),
            filename="t.xml",
        )
        assert doc.tree_ids == ("A", "B", "C")
        assert [tree.line for tree in doc.trees] == [2, 3, 4]
        assert [tree.root.tag for tree in doc.trees] == ["X", "Y", "Z"]
        assert all(tree.filename == "t.xml" for tree in doc.trees)
        assert doc.main_tree_to_execute == "B"
        assert doc.tree("C") is doc.trees[2]
        assert doc.tree("nope") is None
        assert doc.filename == "t.xml"
        assert doc.btcpp_format == "4"
        assert doc.warnings == ()

    def test_main_tree_is_not_checked_by_the_reader(self) -> None:
        doc = read_text(
            wrap('<BehaviorTree ID="A"><X/></BehaviorTree>', root_attrs='main_tree_to_execute="Z"')
        )
        assert doc.main_tree_to_execute == "Z"

    def test_no_main_tree(self) -> None:
        assert read_text(main("<A/>")).main_tree_to_execute is None

    def test_lone_tree_without_id_is_named_behavior_tree_0(self) -> None:
        doc = read_file(DATA / "valid" / "lone_tree_without_id.xml")
        (tree,) = doc.trees
        assert tree.tree_id == "BehaviorTree_0"
        assert tree.generated_id is True
        assert tree.root.tag == "AlwaysSuccess"

    def test_empty_id_counts_as_missing(self) -> None:
        (tree,) = read_text(wrap('<BehaviorTree ID=""><A/></BehaviorTree>')).trees
        assert (tree.tree_id, tree.generated_id) == ("BehaviorTree_0", True)

    def test_written_id_is_not_generated(self) -> None:
        (tree,) = read_text(main("<A/>")).trees
        assert tree.generated_id is False

    def test_document_without_trees(self) -> None:
        doc = read_text('<root BTCPP_format="4"/>')
        assert doc.trees == ()
        assert doc.node_models == ()

    def test_missing_format_is_a_warning(self) -> None:
        doc = read_file(DATA / "valid" / "no_format.xml")
        assert doc.btcpp_format is None
        (warning,) = doc.warnings
        assert isinstance(warning, LoadWarning)
        assert str(warning) == (
            f'File "{DATA / "valid" / "no_format.xml"}", line 1: The first tag of the XML '
            '(<root>) should contain the attribute [BTCPP_format="4"]'
        )
        assert (warning.filename, warning.line) == (str(DATA / "valid" / "no_format.xml"), 1)
        assert doc.tree_ids == ("T",)

    def test_unknown_top_level_elements_are_ignored_with_a_warning(self) -> None:
        doc = read_text(wrap('<Foo/>\n<BehaviorTree ID="T"><A/></BehaviorTree>'), filename="f")
        assert doc.tree_ids == ("T",)
        assert [str(warning) for warning in doc.warnings] == [
            'File "f", line 1: ignoring <Foo>: only <include>, <BehaviorTree> and '
            "<TreeNodesModel> are read under <root>",
        ]

    def test_root_line(self) -> None:
        assert read_text('<?xml version="1.0"?>\n\n<root BTCPP_format="4"/>').line == 3


# --------------------------------------------------------------------------------------------
# TreeNodesModel


class TestTreeNodesModel:
    def test_groot2_project(self) -> None:
        doc = read_file(DATA / "valid" / "groot2_project.xml")
        assert doc.tree_ids == ("MainTree", "PassDoor")
        assert doc.main_tree_to_execute == "MainTree"
        kinds = [(model.kind, model.node_id) for model in doc.node_models]
        assert kinds == [
            ("Action", "OpenDoor"),
            ("Condition", "IsDoorOpen"),
            ("Action", "PickLock"),
            ("Action", "PassThroughDoor"),
            ("SubTree", "PassDoor"),
        ]
        open_door = doc.node_models[0]
        assert open_door.description == "Opens a door"
        (door,) = open_door.ports
        assert (door.name, door.direction, door.default) == ("door", "input", None)
        assert (door.description, door.type_name) == ("the door to open", "std::string")
        assert open_door.line == 25
        assert open_door.filename == str(DATA / "valid" / "groot2_project.xml")

        sub = doc.node_models[4]
        assert [(p.name, p.direction, p.default, p.description) for p in sub.ports] == [
            ("target", "input", "{door}", "which door"),
            ("result", "output", None, "what happened"),
            ("counter", "inout", "7", None),
        ]
        assert [p.line for p in sub.ports] == [35, 36, 37]
        assert list(doc.subtree_ports("PassDoor")) == ["target", "result", "counter"]
        assert doc.subtree_ports("MainTree") == {}

    def test_groot2_port_description_text(self) -> None:
        doc = read_text(
            wrap(
                '<TreeNodesModel><SubTree ID="S">'
                '<input_port name="x" default="7">\n   description\n </input_port>'
                "</SubTree></TreeNodesModel>"
            )
        )
        (port,) = doc.subtree_ports("S").values()
        assert (port.name, port.default, port.description) == ("x", "7", "description")

    def test_same_subtree_model_twice_merges_later_wins(self) -> None:
        doc = read_text(
            wrap(
                "<TreeNodesModel>"
                '<SubTree ID="S"><input_port name="a" default="1"/>'
                '<input_port name="b" default="2"/></SubTree>'
                '<SubTree ID="S"><output_port name="a"/></SubTree>'
                "</TreeNodesModel>"
            )
        )
        ports = doc.subtree_ports("S")
        assert [(p.name, p.direction, p.default) for p in ports.values()] == [
            ("a", "output", None),
            ("b", "input", "2"),
        ]

    def test_groot_entries_are_not_checked(self) -> None:
        """Only SubTree entries are checked, as in BT.CPP; the rest is for Groot."""
        doc = read_text(
            wrap(
                "<TreeNodesModel>"
                '<Action><input_port name="x"/></Action>'  # no ID: skipped
                '<Action ID="A"><input_port/><input_port name="1bad"/><metadata/></Action>'
                '<Unknown ID="U"/>'
                "</TreeNodesModel>"
            )
        )
        (model,) = doc.node_models
        assert (model.kind, model.node_id) == ("Action", "A")
        assert [p.name for p in model.ports] == ["1bad"]

    @pytest.mark.parametrize(
        ("entry", "fragment"),
        [
            ("<SubTree/>", "Missing attribute 'ID' in SubTree element within TreeNodesModel"),
            (
                '<SubTree ID="S"><input_port/></SubTree>',
                "Missing attribute [name] in <input_port> of the SubTree model 'S'",
            ),
            ('<SubTree ID="S"><input_port name=""/></SubTree>', "Port name cannot be empty"),
            (
                '<SubTree ID="S"><output_port name="1x"/></SubTree>',
                "Port name '1x' cannot start with a digit",
            ),
            (
                '<SubTree ID="S"><inout_port name="a b"/></SubTree>',
                "Port name 'a b' contains forbidden character ' '",
            ),
            (
                '<SubTree ID="S"><input_port name="_skipIf"/></SubTree>',
                "Port name '_skipIf' is a reserved attribute name",
            ),
            (
                '<SubTree ID="S"><input_port name="name"/></SubTree>',
                "Port name 'name' is a reserved attribute name",
            ),
        ],
    )
    def test_subtree_model_errors(self, entry: str, fragment: str) -> None:
        with raises_xml(fragment) as info:
            read_text(wrap(f"<TreeNodesModel>\n{entry}</TreeNodesModel>"))
        assert info.value.line == 2


# --------------------------------------------------------------------------------------------
# Includes


class TestIncludes:
    def test_include_tree_load_order_and_relative_paths(self) -> None:
        doc = read_file(INCLUDES / "main.xml")
        # includes first, depth-first, then the including document's own trees (BT.CPP order);
        # common.xml includes sub/nested/deep.xml again: a diamond, loaded once.
        assert doc.tree_ids == ("Deep", "A", "Common", "Main")
        assert doc.main_tree_to_execute == "Main"  # the top document's, not sub/a.xml's
        top = str(INCLUDES / "main.xml")
        assert doc.filename == top
        by_id = {tree.tree_id: tree for tree in doc.trees}
        assert by_id["Deep"].filename == str(INCLUDES / "sub" / "nested" / "deep.xml")
        assert by_id["A"].filename == str(INCLUDES / "sub" / "a.xml")
        assert by_id["Common"].filename == str(INCLUDES / "common.xml")
        assert by_id["Main"].filename == top
        assert by_id["A"].root.filename == by_id["A"].filename
        assert doc.included_files == (
            str(INCLUDES / "sub" / "a.xml"),
            str(INCLUDES / "sub" / "nested" / "deep.xml"),
            str(INCLUDES / "common.xml"),
        )
        # TreeNodesModel entries of included documents count too
        assert doc.subtree_ports("Deep")["speed"].default == "1.5"

    def test_include_from_text_is_relative_to_base_dir(self) -> None:
        doc = read_text(
            wrap('<include path="sub/nested/deep.xml"/><BehaviorTree ID="M"><A/></BehaviorTree>'),
            base_dir=INCLUDES,
        )
        assert doc.tree_ids == ("Deep", "M")
        assert doc.trees[0].filename == str(INCLUDES / "sub" / "nested" / "deep.xml")

    def test_include_from_text_defaults_to_the_working_directory(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        monkeypatch.chdir(INCLUDES / "sub")
        doc = read_text(wrap('<include path="nested/deep.xml"/>'))
        assert doc.tree_ids == ("Deep",)
        assert doc.trees[0].filename == os.path.join("nested", "deep.xml")

    def test_generated_ids_count_in_load_order(self) -> None:
        doc = read_file(INCLUDES / "lone_main.xml")
        assert doc.tree_ids == ("BehaviorTree_0", "Main")
        assert doc.trees[0].generated_id

    def test_cycle(self) -> None:
        a = str(INCLUDES / "cycle_a.xml")
        b = str(INCLUDES / "cycle_b.xml")
        with raises_xml(f"Include cycle: {a} -> {b} -> {a}") as info:
            read_file(a)
        assert (info.value.filename, info.value.line) == (b, 3)

    def test_self_include_is_a_cycle(self, tmp_path: Path) -> None:
        me = tmp_path / "me.xml"
        me.write_text(wrap('\n<include path="me.xml"/>'))
        with raises_xml(f"Include cycle: {me} -> {me}") as info:
            read_file(me)
        assert (info.value.filename, info.value.line) == (str(me), 2)

    def test_error_inside_an_included_file_names_the_chain(self) -> None:
        broken = str(INCLUDES / "sub" / "broken.xml")
        with raises_xml("Error parsing the XML: Opening and ending tag mismatch") as info:
            read_file(INCLUDES / "broken_main.xml")
        assert info.value.filename == broken
        assert info.value.line == 4
        assert f'(included from File "{INCLUDES / "broken_main.xml"}", line 2)' in str(info.value)

    def test_duplicate_tree_across_files_names_both(self) -> None:
        other = INCLUDES / "dup_other.xml"
        with raises_xml(
            f"Duplicate BehaviorTree ID 'Same': already defined at File \"{other}\", line 2"
        ) as info:
            read_file(INCLUDES / "dup_main.xml")
        assert (info.value.filename, info.value.line) == (str(INCLUDES / "dup_main.xml"), 3)

    def test_missing_file(self, tmp_path: Path) -> None:
        top = tmp_path / "top.xml"
        top.write_text(wrap('\n\n<include path="missing.xml"/>'))
        with raises_xml(
            'Cannot read the file included by <include path="missing.xml">: No such file'
        ) as info:
            read_file(top)
        assert (info.value.filename, info.value.line) == (str(top), 3)

    def test_directory_is_not_a_regular_file(self, tmp_path: Path) -> None:
        (tmp_path / "d").mkdir()
        with raises_xml('Cannot read the file included by <include path="d">: Is a directory'):
            read_text(wrap('<include path="d"/>'), base_dir=tmp_path)

    def test_escaping_the_include_root(self, tmp_path: Path) -> None:
        (tmp_path / "outside.xml").write_text(main("<A/>"))
        inner = tmp_path / "project"
        inner.mkdir()
        top = inner / "top.xml"
        top.write_text(wrap('<include path="../outside.xml"/>'))
        with raises_xml(
            f'<include path="../outside.xml"> resolves to "{tmp_path / "outside.xml"}", '
            f'outside the include root "{inner}"'
        ) as info:
            read_file(top)
        assert (info.value.filename, info.value.line) == (str(top), 1)

    def test_etc_passwd_is_refused(self, tmp_path: Path) -> None:
        with raises_xml('<include path="../../../../../../etc/passwd"> resolves to "/etc/passwd"'):
            read_text(wrap('<include path="../../../../../../etc/passwd"/>'), base_dir=tmp_path)

    def test_symlink_resolving_outside_is_refused(self, tmp_path: Path) -> None:
        secret = tmp_path / "secret.xml"
        secret.write_text(main("<Secret/>"))
        inner = tmp_path / "project"
        inner.mkdir()
        (inner / "link.xml").symlink_to(secret)
        with raises_xml(f'<include path="link.xml"> resolves to "{secret}", outside'):
            read_text(wrap('<include path="link.xml"/>'), base_dir=inner)

    def test_symlink_inside_the_root_is_fine(self, tmp_path: Path) -> None:
        (tmp_path / "real.xml").write_text(main("<A/>"))
        (tmp_path / "link.xml").symlink_to(tmp_path / "real.xml")
        doc = read_text(wrap('<include path="link.xml"/>'), base_dir=tmp_path)
        assert doc.tree_ids == ("Main",)

    def test_up_and_down_inside_the_root_is_fine(self, tmp_path: Path) -> None:
        (tmp_path / "a").mkdir()
        (tmp_path / "b").mkdir()
        (tmp_path / "b" / "t.xml").write_text(main("<A/>"))
        top = tmp_path / "a" / "top.xml"
        top.write_text(wrap('<include path="../b/t.xml"/>'))
        doc = read_file(top, limits=ReaderLimits(include_root=tmp_path))
        assert doc.trees[0].filename == str(tmp_path / "b" / "t.xml")

    def test_absolute_paths_are_refused_by_default(self, tmp_path: Path) -> None:
        target = tmp_path / "t.xml"
        target.write_text(main("<A/>"))
        with raises_xml(f'Absolute paths are not allowed in <include path="{target}">'):
            read_text(wrap(f'<include path="{target}"/>'), base_dir=tmp_path)

    def test_absolute_paths_when_allowed(self, tmp_path: Path) -> None:
        target = tmp_path / "t.xml"
        target.write_text(main("<A/>"))
        limits = ReaderLimits(allow_absolute_includes=True)
        doc = read_text(wrap(f'<include path="{target}"/>'), base_dir=tmp_path, limits=limits)
        assert doc.trees[0].filename == str(target)

    def test_absolute_paths_when_allowed_still_stay_in_the_root(self, tmp_path: Path) -> None:
        (tmp_path / "inner").mkdir()
        target = tmp_path / "t.xml"
        target.write_text(main("<A/>"))
        limits = ReaderLimits(allow_absolute_includes=True)
        with raises_xml("outside the include root"):
            read_text(
                wrap(f'<include path="{target}"/>'), base_dir=tmp_path / "inner", limits=limits
            )
        limits = ReaderLimits(allow_absolute_includes=True, include_root=Path("/"))
        doc = read_text(
            wrap(f'<include path="{target}"/>'), base_dir=tmp_path / "inner", limits=limits
        )
        assert doc.tree_ids == ("Main",)

    def test_include_depth_limit(self, tmp_path: Path) -> None:
        for level in range(5):
            (tmp_path / f"f{level}.xml").write_text(wrap(f'<include path="f{level + 1}.xml"/>'))
        (tmp_path / "f5.xml").write_text(main("<A/>"))
        assert read_file(
            tmp_path / "f0.xml", limits=ReaderLimits(max_include_depth=5)
        ).tree_ids == ("Main",)
        with raises_xml('Too many nested includes (limit: 4) at <include path="f5.xml">') as info:
            read_file(tmp_path / "f0.xml", limits=ReaderLimits(max_include_depth=4))
        assert info.value.filename == str(tmp_path / "f4.xml")

    def test_included_file_size_limit(self, tmp_path: Path) -> None:
        (tmp_path / "big.xml").write_text(main("<A/>" * 100))
        with raises_xml(
            'Cannot read the file included by <include path="big.xml">: the XML is too'
        ):
            read_text(
                wrap('<include path="big.xml"/>'),
                base_dir=tmp_path,
                limits=ReaderLimits(max_bytes=200),
            )

    def test_element_limit_counts_includes(self, tmp_path: Path) -> None:
        (tmp_path / "t.xml").write_text(main("<Sequence>" + "<A/>" * 6 + "</Sequence>"))
        xml = wrap('<include path="t.xml"/>')
        assert len(read_text(xml, base_dir=tmp_path).trees[0].root.children) == 6
        with raises_xml("Too many XML elements: 11 (limit: 10)") as info:
            read_text(xml, base_dir=tmp_path, limits=ReaderLimits(max_elements=10))
        assert info.value.filename == str(tmp_path / "t.xml")


# --------------------------------------------------------------------------------------------
# Hardening: DTDs, entities, sizes, depth


@contextmanager
def recursion_limit(extra: int) -> Iterator[None]:
    """Allow only *extra* Python frames above the current ones."""
    depth = 0
    frame: FrameType | None = sys._getframe()
    while frame is not None:
        depth += 1
        frame = frame.f_back
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(depth + extra)
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


class TestHardening:
    def test_billion_laughs_is_refused_without_expansion(self) -> None:
        entities = "".join(f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10))
        xml = f'<?xml version="1.0"?>\n<!DOCTYPE root [<!ENTITY lol0 "lol">{entities}]>\n' + main(
            '<Log message="&lol9;"/>'
        )
        with (
            refused_before_parsing(),
            raises_xml("DTDs and entity declarations are not allowed") as info,
        ):
            read_text(xml)
        assert info.value.line == 2

    def test_external_entity_is_refused_and_nothing_is_read(self, tmp_path: Path) -> None:
        secret = tmp_path / "secret.txt"
        secret.write_text("TOP-SECRET-CONTENT")
        xml = (
            f'<!DOCTYPE root [<!ENTITY x SYSTEM "file://{secret}">]>'
            '<root BTCPP_format="4"><BehaviorTree ID="T"><Log message="&x;"/></BehaviorTree>'
            "</root>"
        )
        with raises_xml("DTDs and entity declarations are not allowed") as info:
            read_text(xml, base_dir=tmp_path)
        assert "TOP-SECRET-CONTENT" not in str(info.value)

    def test_etc_passwd_entity_is_refused(self) -> None:
        xml = '<!DOCTYPE root [<!ENTITY x SYSTEM "file:///etc/passwd">]><root>&x;</root>'
        with raises_xml("DTDs and entity declarations are not allowed") as info:
            read_text(xml)
        assert "root:" not in str(info.value)

    @pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
    @pytest.mark.parametrize(
        "doctype",
        [
            '<!DOCTYPE root SYSTEM "{path}">',
            '<!DOCTYPE root [<!ENTITY x SYSTEM "{path}">]>',
            '<!DOCTYPE root [<!ENTITY % p SYSTEM "{path}"> %p;]>',
            '<!DOCTYPE root PUBLIC "-//X//Y" "file://{path}">',
        ],
        ids=["external-dtd", "external-entity", "parameter-entity", "public-id"],
    )
    def test_nothing_is_opened(self, tmp_path: Path, doctype: str) -> None:
        """The reference points to a FIFO: opening it would block until a writer comes,
        so a read that returns at once never tried to open it."""
        fifo = tmp_path / "fifo"
        os.mkfifo(fifo)
        xml = doctype.format(path=fifo) + '<root BTCPP_format="4">&x;</root>'
        outcome: list[BaseException | None] = []

        def attempt() -> None:
            try:
                read_text(xml, base_dir=tmp_path)
            except BaseException as exc:  # handed over to the test's thread
                outcome.append(exc)
            else:
                outcome.append(None)

        worker = threading.Thread(target=attempt, daemon=True)
        worker.start()
        worker.join(timeout=10)
        if worker.is_alive():  # unblock the parser so the thread can end, then fail
            with open(fifo, "wb"):
                pass
            pytest.fail("the reader opened the file named in the DTD")
        (error,) = outcome
        assert isinstance(error, XMLError)
        assert "DTDs and entity declarations are not allowed" in str(error)

    @pytest.mark.parametrize(
        "prolog",
        [
            "",
            '<?xml version="1.0" encoding="UTF-8"?>',
            '<?xml version="1.0"?>\n<!-- a comment -->\n',
            "\ufeff",
            "  \n<?pi data?>",
        ],
    )
    def test_doctype_after_any_prolog_is_refused(self, prolog: str) -> None:
        with raises_xml("DTDs and entity declarations are not allowed"):
            read_text(prolog + "<!DOCTYPE root><root/>")

    def test_doctype_in_utf16_bytes_is_refused(self) -> None:
        xml = '<?xml version="1.0" encoding="UTF-16"?><!DOCTYPE root [<!ENTITY a "b">]><root/>'
        with raises_xml("DTDs and entity declarations are not allowed"):
            read_text(xml.encode("utf-16"))

    def test_doctype_text_inside_a_comment_is_fine(self) -> None:
        doc = read_text('<!-- <!DOCTYPE root> -->\n<root BTCPP_format="4"/>')
        assert doc.line == 2

    def test_undeclared_entity_is_a_syntax_error(self) -> None:
        with raises_xml("Error parsing the XML: Entity 'x' not defined"):
            read_text(main('<Log message="&x;"/>'))

    def test_size_limit_before_parsing(self) -> None:
        xml = main("<A/>")
        limits = ReaderLimits(max_bytes=len(xml) - 1)
        with raises_xml(f"The XML is too large: {len(xml)} bytes (limit: {len(xml) - 1} bytes)"):
            read_text(xml.encode(), limits=limits)
        with raises_xml("The XML is too large"):
            read_text(xml, limits=limits)
        assert read_text(xml, limits=ReaderLimits(max_bytes=len(xml))).tree_ids == ("Main",)

    def test_size_limit_counts_bytes_not_characters(self) -> None:
        xml = main('<A x="ééééé"/>')
        with raises_xml("The XML is too large"):
            read_text(xml, limits=ReaderLimits(max_bytes=len(xml)))

    def test_file_size_limit(self, tmp_path: Path) -> None:
        path = tmp_path / "t.xml"
        path.write_text(main("<A/>" * 100))
        with raises_xml("Cannot read the XML file: the XML is too large") as info:
            read_file(path, limits=ReaderLimits(max_bytes=100))
        assert info.value.filename == str(path)

    def test_default_limits(self) -> None:
        expected = ReaderLimits(
            max_bytes=16 * 1024 * 1024,
            max_depth=1000,
            max_elements=1_000_000,
            max_include_depth=32,
            allow_absolute_includes=False,
            include_root=None,
        )
        assert expected == DEFAULT_LIMITS

    @pytest.mark.parametrize(
        "bad",
        [{"max_bytes": 0}, {"max_depth": 0}, {"max_elements": 0}, {"max_include_depth": -1}],
    )
    def test_limits_are_checked(self, bad: dict[str, int]) -> None:
        with pytest.raises(ValueError, match=f"ReaderLimits.{next(iter(bad))} must"):
            ReaderLimits(**bad)  # type: ignore[arg-type]

    def test_5000_nested_elements_are_refused_cleanly(self) -> None:
        xml = main("<Inverter>\n" * 5000 + "<A/>" + "</Inverter>" * 5000)
        with raises_xml("Maximum XML nesting depth exceeded") as info:
            read_text(xml)
        assert "too deeply nested" in str(info.value)
        assert info.value.line is not None

    def test_depth_limit_of_the_reader(self) -> None:
        xml = main("<D>\n" * 6 + "<A/>" + "</D>" * 6)
        assert read_text(xml, limits=ReaderLimits(max_depth=7)).trees
        with raises_xml("Maximum XML nesting depth exceeded (limit: 6)") as info:
            read_text(xml, limits=ReaderLimits(max_depth=6))
        assert info.value.line == 7

    def test_deepest_tree_the_parser_allows_needs_no_recursion(self) -> None:
        depth = 1000  # the default limit
        xml = main("<Inverter>" * (depth - 1) + "<A/>" + "</Inverter>" * (depth - 1))
        with recursion_limit(60):
            doc = read_text(xml)
        deepest = list(doc.trees[0].root.iter_nodes())
        assert len(deepest) == depth
        assert deepest[-1].tag == "A"

    def test_one_level_deeper_than_the_default_limit_is_refused(self) -> None:
        xml = main("<Inverter>" * 1000 + "<A/>" + "</Inverter>" * 1000)
        with raises_xml("Maximum XML nesting depth exceeded (limit: 1000)"):
            read_text(xml)

    def test_beyond_the_parser_limit_is_refused_clearly(self) -> None:
        xml = main("<Inverter>" * 2100 + "<A/>" + "</Inverter>" * 2100)
        with raises_xml("Maximum XML nesting depth exceeded (limit: 2048 nested XML elements"):
            read_text(xml, limits=ReaderLimits(max_depth=5000))

    def test_100000_children_load(self) -> None:
        xml = main("<Sequence>\n" + '<AlwaysSuccess name="a"/>\n' * 100_000 + "</Sequence>")
        doc = read_text(xml)
        children = doc.trees[0].root.children
        assert len(children) == 100_000
        assert children[-1].line == 100_001  # beyond libxml2's 16-bit line counter

    def test_element_limit(self) -> None:
        xml = main("<Sequence>" + "<A/>" * 10 + "</Sequence>")
        # root + BehaviorTree + Sequence + 10
        assert read_text(xml, limits=ReaderLimits(max_elements=13)).trees
        with raises_xml("Too many XML elements: 13 (limit: 12)"):
            read_text(xml, limits=ReaderLimits(max_elements=12))


# --------------------------------------------------------------------------------------------
# Syntax errors and line numbers


SYNTAX_ERRORS: list[tuple[str, str, int, int]] = [
    # (document, fragment, line, column)
    ("<root><a></root>", "Opening and ending tag mismatch: a line 1 and root", 1, 17),
    ("<root>\n  <a x='1' x='2'/>\n</root>", "Attribute x redefined", 2, 17),
    ("<root>\n<a>\n</root>", "Opening and ending tag mismatch: a line 2 and root", 3, 8),
    ("", "Document is empty", 1, 1),
    ("<root/>junk", "Extra content at the end of the document", 1, 8),
    ("<root>\n<a b=c/></root>", "AttValue: \" or ' expected", 2, 6),
    ("<root>\n\n<a>&bad;</a></root>", "Entity 'bad' not defined", 3, 9),
]


@pytest.mark.parametrize(("xml", "fragment", "line", "column"), SYNTAX_ERRORS)
def test_syntax_errors(xml: str, fragment: str, line: int, column: int) -> None:
    with raises_xml(f"Error parsing the XML: {fragment}") as info:
        read_text(xml, filename="bad.xml")
    error = info.value
    assert (error.filename, error.line, error.column) == ("bad.xml", line, column)
    assert str(error).startswith(f'File "bad.xml", line {line}, column {column}: Error parsing')


def test_syntax_error_quotes_the_line_with_a_caret() -> None:
    with pytest.raises(XMLError) as info:
        read_text("<root>\n  <a></b>\n</root>")
    assert info.value.column == 10  # libxml2 points just past the bad end tag
    assert str(info.value).endswith("\n      <a></b>\n             ^")


@pytest.mark.parametrize(
    ("xml", "expected"),
    [
        # multi-line start tags: the line of '<', not of '>' (what lxml reports)
        ('<root>\n<BehaviorTree ID="M">\n<A\n  x="1"\n  y="2"\n/>\n</BehaviorTree></root>', 3),
        ('<root>\n<BehaviorTree\n ID="M"><A x="a>b\n"/></BehaviorTree></root>', 3),
        # comments, CDATA and PIs holding '<' before the element
        (
            '<root>\n<BehaviorTree ID="M"><!-- <X\n> --><Sequence><![CDATA[<Y\n/>]]>'
            "<?p <Z\n?><A\n/></Sequence></BehaviorTree></root>",
            5,
        ),
        # CRLF line ends
        ('<root>\r\n<BehaviorTree ID="M">\r\n<A\r\n/>\r\n</BehaviorTree></root>', 3),
    ],
)
def test_line_numbers_of_multiline_start_tags(xml: str, expected: int) -> None:
    deepest = list(read_text(xml).trees[0].root.iter_nodes())[-1]
    assert deepest.tag == "A"
    assert deepest.line == expected


def test_line_numbers_of_everything() -> None:
    xml = (
        '<?xml version="1.0"?>\n'  # 1
        '<root BTCPP_format="4"\n'  # 2
        '      main_tree_to_execute="M">\n'  # 3
        '  <BehaviorTree ID="M">\n'  # 4
        "    <Sequence><A/>\n"  # 5
        "      <B\n"  # 6
        '         x="1"/><C/>\n'  # 7
        "    </Sequence>\n"  # 8
        "  </BehaviorTree>\n"  # 9
        "  <TreeNodesModel>\n"  # 10
        '    <SubTree ID="M"><input_port\n'  # 11
        '      name="p"/></SubTree>\n'  # 12
        "  </TreeNodesModel>\n"  # 13
        "</root>\n"
    )
    doc = read_text(xml)
    assert doc.line == 2
    (tree,) = doc.trees
    assert tree.line == 4
    assert [(n.tag, n.line) for n in tree.root.iter_nodes()] == [
        ("Sequence", 5),
        ("A", 5),
        ("B", 6),
        ("C", 7),
    ]
    (model,) = doc.node_models
    assert model.line == 11
    assert model.ports[0].line == 11


def test_line_numbers_after_a_comment_header() -> None:
    with raises_xml("must have exactly 1 child") as info:
        read_file(DATA / "invalid" / "two_tree_children.xml")
    assert info.value.line == 3


# --------------------------------------------------------------------------------------------
# Text, bytes, encodings, files


class TestInputs:
    def test_str_with_an_encoding_declaration(self) -> None:
        doc = read_text('<?xml version="1.0" encoding="ISO-8859-1"?>' + main('<A x="é✓"/>'))
        assert doc.trees[0].root.get("x") == "é✓"

    def test_bytes_follow_their_declaration(self) -> None:
        xml = '<?xml version="1.0" encoding="ISO-8859-1"?>' + main('<A x="é"/>')
        assert read_text(xml.encode("latin-1")).trees[0].root.get("x") == "é"

    def test_utf16_bytes(self) -> None:
        doc = read_text(main('<A\n x="é"/>').encode("utf-16"))
        assert doc.trees[0].root.get("x") == "é"
        assert doc.trees[0].root.line == 1

    def test_utf8_bom(self) -> None:
        assert read_text(b"\xef\xbb\xbf" + main("<A/>").encode()).tree_ids == ("Main",)

    def test_str_that_is_not_unicode(self) -> None:
        with raises_xml("The XML text is not valid Unicode"):
            read_text(main('<A x="\udc80"/>'))

    def test_unknown_encoding(self) -> None:
        with raises_xml("Error parsing the XML: Unsupported encoding"):
            read_text(b'<?xml version="1.0" encoding="bogus"?><root/>')

    def test_read_file_accepts_str_and_path(self) -> None:
        path = DATA / "valid" / "groot2_project.xml"
        assert read_file(str(path)).tree_ids == read_file(path).tree_ids
        assert read_file(str(path)).filename == str(path)

    def test_relative_filename_is_kept_as_given(self, monkeypatch: pytest.MonkeyPatch) -> None:
        monkeypatch.chdir(DATA)
        doc = read_file(os.path.join("includes", "main.xml"))
        assert doc.filename == os.path.join("includes", "main.xml")
        assert doc.trees[0].filename == os.path.join("includes", "sub", "nested", "deep.xml")

    def test_missing_top_file(self, tmp_path: Path) -> None:
        path = tmp_path / "nope.xml"
        with raises_xml("Cannot read the XML file: No such file or directory") as info:
            read_file(path)
        assert info.value.filename == str(path)
        assert info.value.line is None

    def test_error_pickles(self) -> None:
        with pytest.raises(XMLError) as info:
            read_text("<tree/>", filename="f.xml")
        copy = pickle.loads(pickle.dumps(info.value))
        assert str(copy) == str(info.value)


# --------------------------------------------------------------------------------------------
# The corpus under tests/data/xml/{valid,invalid}


def _corpus(kind: str) -> list[Path]:
    return sorted((DATA / kind).glob("*.xml"))


@pytest.mark.parametrize("path", _corpus("valid"), ids=lambda p: p.name)
def test_valid_corpus(path: Path) -> None:
    doc = read_file(path)
    assert isinstance(doc, Document)
    assert doc.trees
    assert all(isinstance(tree, TreeDefinition) for tree in doc.trees)


@pytest.mark.parametrize("path", _corpus("invalid"), ids=lambda p: p.name)
def test_invalid_corpus(path: Path) -> None:
    """Each file says what it expects in a comment: ``<!-- error: FRAGMENT -->``."""
    text = path.read_text(encoding="utf-8")
    marker = "<!-- error: "
    start = text.index(marker) + len(marker)
    fragment = text[start : text.index(" -->", start)]
    with raises_xml(fragment) as info:
        read_file(path)
    assert info.value.filename == str(path)


# --------------------------------------------------------------------------------------------
# Fuzzing: any mutation of a valid document gives a Document or an XMLError, nothing else


SEED = (DATA / "valid" / "groot2_project.xml").read_bytes()
_MUTATION_BYTES = st.sampled_from(
    [bytes([byte]) for byte in b"<>/\"'&;=!?[] \n\x00\xff\xc3"]
    + [b"ID", b"SubTree", b"<!DOCTYPE", b"&#127;", b"<include path='x'/>", b"]]>", b"<!--"]
)


@st.composite
def mutated_bytes(draw: st.DrawFn) -> bytes:
    data = bytearray(SEED)
    for _ in range(draw(st.integers(1, 6))):
        position = draw(st.integers(0, len(data)))
        action = draw(st.sampled_from(["insert", "delete", "replace", "duplicate"]))
        if action == "insert":
            data[position:position] = draw(st.one_of(_MUTATION_BYTES, st.binary(max_size=4)))
        elif action == "delete":
            del data[position : position + draw(st.integers(1, 20))]
        elif action == "replace":
            data[position : position + 1] = draw(st.binary(min_size=1, max_size=2))
        else:
            end = min(len(data), position + draw(st.integers(1, 80)))
            data[position:position] = data[position:end]
    return bytes(data)


def _read_or_xml_error(read: Callable[[], Document]) -> None:
    try:
        doc = read()
    except XMLError as exc:
        assert str(exc)
    else:
        assert isinstance(doc, Document)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_bytes())
def test_fuzz_bytes(data: bytes) -> None:
    _read_or_xml_error(lambda: read_text(data, base_dir=DATA / "valid"))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_fuzz_text(data: st.DataObject) -> None:
    text = SEED.decode("utf-8")
    position = data.draw(st.integers(0, len(text)))
    cut = data.draw(st.integers(0, 10))
    insert = data.draw(st.text(max_size=8))
    mutated = text[:position] + insert + text[position + cut :]
    _read_or_xml_error(lambda: read_text(mutated, filename="fuzz.xml", base_dir=DATA / "valid"))
