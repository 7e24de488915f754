"""aiobt.check from Python: columns found in the text, errors found by the whole-tree pass,
reader warnings, and each lint rule's edge cases."""

from __future__ import annotations

from pathlib import Path

import pytest

from aiobt.check import lint_file, validate_file
from aiobt.check.diagnostics import Diagnostic


def _write(tmp_path: Path, body: str, extra: str = "") -> Path:
    path = tmp_path / "t.xml"
    path.write_text(
        f'<root BTCPP_format="4" main_tree_to_execute="Main">\n'
        f'<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n{extra}</root>\n'
    )
    return path


def _where(found: list[Diagnostic]) -> list[tuple[int | None, int | None, str]]:
    return [(d.line, d.column, d.code) for d in found]


def test_elements_sharing_a_line_each_get_their_column(tmp_path: Path) -> None:
    path = _write(tmp_path, "<Sequence><Nope1/><AlwaysSuccess/><Nope2/><Nope1/></Sequence>")
    assert _where(validate_file(path)) == [
        (3, 11, "unknown-node"),
        (3, 35, "unknown-node"),
        (3, 43, "unknown-node"),
    ]


def test_an_attribute_on_a_later_line_of_its_tag(tmp_path: Path) -> None:
    path = _write(tmp_path, '<Sleep\n    name="s"\n    msec="x"/>')
    [found] = validate_file(path)
    assert (found.line, found.column, found.source) == (5, 5, '    msec="x"/>')


def test_a_script_column_counts_entities_as_one_character(tmp_path: Path) -> None:
    path = _write(tmp_path, '<Script code="a := 1 &lt; 2 &amp;&amp; )"/>')
    [found] = validate_file(path)
    assert found.code == "script-syntax"
    assert found.source is not None and found.column is not None
    assert found.source[found.column - 1] == ")"


def test_type_clash_between_nodes_is_found_by_the_whole_tree_pass(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        '<Sequence>\n<Sleep msec="{t}"/>\n<Script code="x := 1"/>\n'
        '<UnsetBlackboard key="{t}"/>\n</Sequence>',
    )
    found = validate_file(path)
    assert _where(found) == [(6, 1, "port")]
    assert found[0].message.startswith(
        "<UnsetBlackboard>: The creation of the tree failed because the port [t] was initially "
        "created with type [int]"
    )


def test_subtree_recursion_and_missing_main_tree(tmp_path: Path) -> None:
    path = tmp_path / "t.xml"
    path.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="Nope">\n'
        '<BehaviorTree ID="A"><SubTree ID="B"/></BehaviorTree>\n'
        '<BehaviorTree ID="B"><SubTree ID="A"/></BehaviorTree>\n</root>\n'
    )
    found = validate_file(path)
    assert [(d.line, d.message) for d in found] == [
        (
            1,
            "main_tree_to_execute names the tree 'Nope', which is not defined (the trees: A, B)",
        ),
        (
            2,
            "Recursive behavior tree cycle detected: tree 'B' references itself (directly or "
            "indirectly): B -> A -> B",
        ),
        (
            3,
            "Recursive behavior tree cycle detected: tree 'A' references itself (directly or "
            "indirectly): A -> B -> A",
        ),
    ]


def test_reader_warnings_are_warnings(tmp_path: Path) -> None:
    path = tmp_path / "t.xml"
    path.write_text('<root><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree></root>\n')
    [found] = validate_file(path)
    assert (found.severity, found.code, found.line) == ("warning", "xml", 1)


def test_tree_id_that_is_a_node_id(tmp_path: Path) -> None:
    path = tmp_path / "t.xml"
    path.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="Sleep"><AlwaysSuccess/></BehaviorTree></root>\n'
    )
    assert _where(validate_file(path)) == [(1, 24, "xml")]


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        # A pre-condition makes the always-succeeding child conditional.
        ('<Fallback><AlwaysSuccess _skipIf="a"/><AlwaysFailure/></Fallback>', []),
        ('<Fallback><AlwaysSuccess _successIf="a"/><AlwaysFailure/></Fallback>', [3]),
        (
            "<ReactiveFallback><ForceSuccess><AlwaysFailure/></ForceSuccess>"
            "<AlwaysFailure/></ReactiveFallback>",
            [3],
        ),
        ("<Sequence><AlwaysFailure/><AlwaysSuccess/></Sequence>", [3]),
        ('<Sequence><AlwaysFailure _skipIf="a"/><AlwaysSuccess/></Sequence>', []),
        ("<Fallback><AlwaysFailure/><AlwaysSuccess/></Fallback>", []),
    ],
)
def test_unreachable_child(tmp_path: Path, body: str, expected: list[int]) -> None:
    found = lint_file(_write(tmp_path, body), disable={"unwritten-key"})
    assert [d.line for d in found if d.code == "unreachable-child"] == expected


@pytest.mark.parametrize(
    ("body", "warned"),
    [
        ('<Sequence><Script code="k := 1"/><Sleep msec="{k}"/></Sequence>', False),
        (
            '<Sequence><SetBlackboard output_key="k" value="1"/><Sleep msec="{k}"/></Sequence>',
            False,
        ),
        (
            '<Sequence><SetBlackboard output_key="{k}" value="1"/><Sleep msec="{k}"/></Sequence>',
            False,
        ),
        ('<Sleep msec="{k}"/>', True),
        ('<Sleep msec="{@k}"/>', True),
        ('<Sequence><Script code="@k := 1"/><Sleep msec="{k}"/></Sequence>', False),
        ('<Sequence><Script code="k := 1"/><Sleep msec="{@k}"/></Sequence>', False),
    ],
)
def test_unwritten_key(tmp_path: Path, body: str, warned: bool) -> None:
    found = lint_file(_write(tmp_path, body))
    assert any(d.code == "unwritten-key" for d in found) is warned


def test_unwritten_key_in_subtrees(tmp_path: Path) -> None:
    body = '<Sequence><SubTree ID="S" x="{a}"/><SubTree ID="R" _autoremap="true"/></Sequence>'
    extra = (
        '<BehaviorTree ID="S"><Sequence><Sleep msec="{x}"/><Sleep msec="{y}"/></Sequence>'
        '</BehaviorTree>\n<BehaviorTree ID="R"><Sleep msec="{z}"/></BehaviorTree>\n'
    )
    found = lint_file(_write(tmp_path, body, extra), disable={"undeclared-subtree-port"})
    assert [d.message for d in found] == [
        "<Sleep> reads the key [y] through port [msec], but nothing in tree 'S' writes it "
        "(unless the application sets it before the run, the read fails)"
    ]


def test_unused_subtree_model_entry(tmp_path: Path) -> None:
    extra = (
        "<TreeNodesModel>\n"
        '<SubTree ID="Main"><input_port name="p" default="1"/></SubTree>\n'
        "</TreeNodesModel>\n"
    )
    found = lint_file(_write(tmp_path, "<AlwaysSuccess/>", extra))
    assert [d.message for d in found] == [
        'the <TreeNodesModel> entry <SubTree ID="Main"> is unused: no <SubTree ID="Main"> '
        "refers to it"
    ]


def test_unknown_rule_is_a_value_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"^unknown lint rule\(s\): nope \(rules: "):
        lint_file(_write(tmp_path, "<AlwaysSuccess/>"), disable={"nope"})
