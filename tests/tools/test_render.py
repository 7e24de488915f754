"""aiobt.render from Python: the built-in layout never overlaps boxes and frames hold their
SubTree's boxes (Hypothesis over random trees), deep trees, escaping in each format."""

from __future__ import annotations

import sys
from xml.etree import ElementTree

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aiobt import BehaviorTreeFactory
from aiobt.render import build_graph, render, to_dot, to_mermaid, to_svg
from aiobt.render.graph import DrawNode
from aiobt.render.layout import layout
from aiobt.status import NodeType
from aiobt.xml.reader import read_text


def _graph(xml: str, tree_id: str = "Main", *, expand: bool = True) -> DrawNode:
    return build_graph(read_text(xml), BehaviorTreeFactory(), tree_id, expand=expand)


@st.composite
def trees(draw: st.DrawFn, depth: int = 0) -> str:
    """Random XML of controls, decorators, leaves with ports and SubTree calls."""
    if depth >= 4 or draw(st.booleans()):
        if draw(st.integers(0, 4)) == 0:
            return f'<SubTree ID="S{draw(st.integers(0, 2))}"/>'
        name = "x" * draw(st.integers(0, 30))
        return f'<Sleep msec="{{{name or "k"}}}" _skipIf="{name} == 1"/>'
    if draw(st.booleans()):
        return f"<Inverter>{draw(trees(depth + 1))}</Inverter>"
    children = draw(st.lists(trees(depth + 1), min_size=1, max_size=4))
    return f"<Sequence>{''.join(children)}</Sequence>"


def _document(main: str) -> str:
    subs = "".join(
        f'<BehaviorTree ID="S{i}"><Sequence><AlwaysSuccess/><Sleep msec="{i}"/></Sequence>'
        "</BehaviorTree>"
        for i in range(3)
    )
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{main}</BehaviorTree>{subs}</root>'


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return a[0] < b[0] + b[2] and b[0] < a[0] + a[2] and a[1] < b[1] + b[3] and b[1] < a[1] + a[3]


@settings(max_examples=60, deadline=None)
@given(trees())
def test_layout_boxes_never_overlap_and_frames_hold_their_boxes(main: str) -> None:
    root = _graph(_document(main))
    placed = layout(root)
    rects = [(b.x, b.y, b.width, b.height) for b in placed.boxes]
    for i, first in enumerate(rects):
        assert first[0] >= 0 and first[0] + first[2] <= placed.width + 1e-6
        for second in rects[i + 1 :]:
            assert not _overlap(first, second)
    where = {id(b.node): b for b in placed.boxes}
    expanded = [b.node for b in placed.boxes if b.node.expanded]
    assert len(placed.frames) == len(expanded)
    for frame, node in zip(placed.frames, expanded, strict=True):
        for inner in node.children[0].iter_nodes():
            box = where[id(inner)]
            assert frame.x <= box.x and box.x + box.width <= frame.x + frame.width + 1e-6
            assert frame.y < box.y and box.y + box.height < frame.y + frame.height


def test_a_deep_chain_lays_out_without_recursion() -> None:
    depth, levels = 900, 5  # the reader's nesting limit is 1,000; SubTrees go deeper
    trees = []
    for level in range(levels):
        leaf = f'<SubTree ID="T{level + 1}"/>' if level + 1 < levels else "<AlwaysSuccess/>"
        chain = "<Inverter>" * depth + leaf + "</Inverter>" * depth
        trees.append(f'<BehaviorTree ID="T{level}">{chain}</BehaviorTree>')
    root = _graph(f'<root BTCPP_format="4">{"".join(trees)}</root>', "T0")
    svg = to_svg(root)
    assert svg.count('<g class="node') == depth * levels + levels


def test_kinds_and_collapsed_subtrees() -> None:
    xml = _document('<Sequence><SubTree ID="S1"/><Unknown/></Sequence>')
    expanded = _graph(xml)
    assert [n.kind for n in expanded.iter_nodes()] == [
        NodeType.CONTROL,
        NodeType.SUBTREE,
        NodeType.CONTROL,
        NodeType.ACTION,
        NodeType.ACTION,
        NodeType.UNDEFINED,
    ]
    collapsed = _graph(xml, expand=False)
    assert [n.title for n in collapsed.iter_nodes()] == ["Sequence", "SubTree: S1", "Unknown"]


def test_recursive_subtree_is_drawn_collapsed() -> None:
    xml = (
        '<root BTCPP_format="4"><BehaviorTree ID="Main"><SubTree ID="Main"/></BehaviorTree></root>'
    )
    root = _graph(xml)
    assert [n.title for n in root.iter_nodes()] == ["SubTree: Main"]


def test_text_is_escaped_in_every_format() -> None:
    xml = _document(
        '<Sequence name="a &quot;b&quot; &lt;c&gt; #1 &amp;"><Script code="x := \'&lt;&gt;\'"/>'
        "</Sequence>"
    )
    root = _graph(xml)
    mermaid = to_mermaid(root)
    assert 'n1["<b>Sequence</b><br/>#quot;a #quot;b#quot; #lt;c#gt; #35;1 #amp;#quot;"]' in mermaid
    dot = to_dot(root, 'say "hi"')
    assert dot.startswith('digraph "say \\"hi\\"" {')
    assert "&quot;a &quot;b&quot; &lt;c&gt; #1 &amp;&quot;" in dot
    svg = ElementTree.fromstring(render(root, "svg", engine="builtin", title="<t>"))
    texts = [t.text for t in svg.iter("{http://www.w3.org/2000/svg}text")]
    assert '"a "b" <c> #1 &"' in texts
    assert "code ← x := '<>'" in texts


def test_long_lines_are_cut() -> None:
    root = _graph(_document(f"<Script code=\"x := '{'y' * 300}'\"/>"))
    texts = [
        t.text
        for t in ElementTree.fromstring(to_svg(root)).iter("{http://www.w3.org/2000/svg}text")
    ]
    assert texts[1] is not None and len(texts[1]) == 60 and texts[1].endswith("…")


@pytest.mark.skipif(
    sys.version_info[:2] != (3, 11),
    reason="docs/images/patrol.svg is made on CI's main Python (3.11): Python 3.12's float "
    "sum() is more exact, so a coordinate can round the other way in the last digit",
)
def test_the_picture_in_the_docs_is_current() -> None:
    """docs/images/patrol.svg is `aiobt render docs/trees/patrol.xml --format svg --engine
    builtin` (regenerate it with `make docs-images`)."""
    from pathlib import Path

    from aiobt.check.models import register_models

    docs = Path(__file__).resolve().parents[2] / "docs"
    document = read_text((docs / "trees" / "patrol.xml").read_text())
    factory = BehaviorTreeFactory()
    register_models(factory, [document])
    root = build_graph(document, factory, "Patrol")
    expected = render(root, "svg", title="Patrol", engine="builtin")
    assert (docs / "images" / "patrol.svg").read_text() == expected
