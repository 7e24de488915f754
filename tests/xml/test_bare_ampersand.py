"""A bare ``&`` in attribute values and text, as BT.CPP's tutorials write scripts
(``code="a && b"``): tinyxml2 keeps it, and so does aiobt. Everything else stays as strict as
before: references are decoded, an unknown entity is an error, no entity is ever expanded,
and every line and column is exact (the mask is one byte for one)."""

from __future__ import annotations

import pytest

from aiobt.errors import XMLError
from aiobt.xml import read_text


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4">\n<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n</root>'


def code_of(body: str) -> str | None:
    tree = read_text(wrap(body)).tree("Main")
    assert tree is not None
    return tree.root.get("code")


@pytest.mark.parametrize(
    ("written", "read"),
    [
        ("a && b", "a && b"),
        ("a &&b", "a &&b"),
        ("x := 'R&D'", "x := 'R&D'"),
        ("&", "&"),
        ("a & b &", "a & b &"),
        ("a &amp;&amp; b && c", "a && b && c"),
        ("&#38;& &#x26;", "&& &"),
        ("&lt x", "&lt x"),  # no ';': no reference
        ("&# x", "&# x"),
        ("'&&' .. &quot;&&&quot;", "'&&' .. \"&&\""),
    ],
)
def test_bare_ampersands_are_kept(written: str, read: str) -> None:
    assert code_of(f'<Script code="{written}"/>') == read


def test_in_text_and_single_quotes_too() -> None:
    xml = wrap("<Script code='a && b'/>").replace(
        "</root>",
        '<TreeNodesModel><Action ID="Pick"><description>Pick & place</description>'
        "</Action></TreeNodesModel></root>",
    )
    document = read_text(xml)
    (model,) = document.node_models
    assert model.description == "Pick & place"
    tree = document.tree("Main")
    assert tree is not None
    assert tree.root.get("code") == "a && b"


def test_comments_cdata_and_pis_are_left_alone() -> None:
    xml = wrap('<!-- a && b --><Script code="x && y"/><?pi & ?>')
    tree = read_text(xml).tree("Main")
    assert tree is not None
    assert tree.root.get("code") == "x && y"


def test_an_unknown_entity_is_still_an_error() -> None:
    # The same message and column as for "a xx &nbsp; b": the mask moves nothing.
    with pytest.raises(XMLError) as info:
        read_text(wrap('<Script code="a && &nbsp; b"/>'), filename="t.xml")
    assert str(info.value) == (
        "File \"t.xml\", line 3, column 26: Error parsing the XML: Entity 'nbsp' not defined\n"
        '    <Script code="a && &nbsp; b"/>\n'
        "                             ^"
    )


def test_columns_after_a_bare_ampersand_are_exact() -> None:
    with pytest.raises(XMLError) as info:
        read_text(wrap('<Script code="a && b" && />'), filename="t.xml")
    assert (info.value.line, info.value.column) == (3, 23)
    assert str(info.value).endswith(
        '\n    <Script code="a && b" && />\n' + " " * 4 + " " * 22 + "^"
    )


def test_lines_of_elements_after_it_are_exact() -> None:
    tree = read_text(wrap('<Sequence>\n<Script code="a && b"/>\n\n<Script code="c"/></Sequence>'))
    main = tree.tree("Main")
    assert main is not None
    assert [node.line for node in main.root.iter_nodes()] == [3, 4, 6]


@pytest.mark.parametrize("own_del", ["\x7f", "&#127;", "&#x7F;", "&#0127;"])
def test_a_document_with_a_del_of_its_own_is_not_masked(own_del: str) -> None:
    """The mask could not be told apart from the document's own DEL: such a document keeps
    the strict rule (and a DEL is unusual enough in a tree file)."""
    with pytest.raises(XMLError, match="xmlParseEntityRef: no name"):
        read_text(wrap(f'<Script name="{own_del}" code="a && b"/>'))


def test_utf16_documents_keep_the_strict_rule() -> None:
    data = wrap('<Script code="a && b"/>').encode("utf-16")
    with pytest.raises(XMLError, match="xmlParseEntityRef: no name"):
        read_text(data)
    assert read_text(wrap('<Script code="a &amp;&amp; b"/>').encode("utf-16")).trees
