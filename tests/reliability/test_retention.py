"""A service creating a tree per request: ``create_tree_from_text`` keeps nothing per call
beyond what the returned tree holds (a bounded cache of parsed texts aside).

Measured with tracemalloc and object counts, never with time: before the fix every call kept
its parsed document (about 2 KB for the tree below), so 1,000 calls kept 2 MB and every later
``create_tree`` walked all of them.
"""

from __future__ import annotations

import gc
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import pytest

import aiobt
from aiobt.factory import DOCUMENT_CACHE_SIZE
from aiobt.xml.model import NodeElement

#: Eight nodes, pre/post conditions and a SubTree with a TreeNodesModel: what a request sends.
XML = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <AlwaysSuccess _skipIf="false"/>
      <Fallback><AlwaysFailure/><AlwaysSuccess _onSuccess="done := true"/></Fallback>
      <Script code="a := 1"/>
      <SubTree ID="Dock" goal="{{goal}}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock"><AlwaysSuccess/></BehaviorTree>
  <TreeNodesModel><SubTree ID="Dock"><input_port name="goal"/></SubTree></TreeNodesModel>
  <!-- request {request:06d} -->
</root>"""

CALLS = 1000
#: Bytes the whole run may keep: a few allocator leftovers, nothing per call.
ALLOWED = 16 * 1024


def same_text(index: int) -> str:
    return XML.format(request=0)


def distinct_text(index: int) -> str:
    return XML.format(request=index)  # the same length every time: the cache stays as large


def retained_bytes(factory: aiobt.BehaviorTreeFactory, text: Callable[[int], str]) -> int:
    """What ``CALLS`` more calls keep, after the cache and every lazy structure are warm."""

    def serve(start: int) -> None:
        for index in range(start, start + CALLS):
            tree = factory.create_tree_from_text(text(index))
            assert tree.root_node.name == "Sequence"
            del tree

    tracemalloc.start()
    try:
        serve(0)
        gc.collect()
        before = tracemalloc.take_snapshot()
        serve(CALLS)
        gc.collect()
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    return sum(stat.size_diff for stat in after.compare_to(before, "filename"))


@pytest.mark.parametrize("text", [same_text, distinct_text], ids=["same-text", "distinct-texts"])
def test_create_tree_from_text_keeps_nothing_per_call(text: Callable[[int], str]) -> None:
    factory = aiobt.BehaviorTreeFactory()
    assert retained_bytes(factory, text) < ALLOWED


def _elements() -> int:
    gc.collect()
    return sum(1 for obj in gc.get_objects() if isinstance(obj, NodeElement))


def test_parsed_documents_are_bounded() -> None:
    # Counted against what the process held before: other tests' trees may still be alive.
    before = _elements()
    factory = aiobt.BehaviorTreeFactory()
    for index in range(3 * DOCUMENT_CACHE_SIZE):
        factory.create_tree_from_text(distinct_text(index))
    elements = _elements() - before
    # Each cached document holds 8 elements; the registered trees are those of one of them.
    assert elements <= DOCUMENT_CACHE_SIZE * 8
    assert factory.registered_behavior_trees() == ["Main", "Dock"]


def test_the_returned_tree_keeps_what_it_needs() -> None:
    """The tree outlives the cache entry of its text: it holds its own elements."""
    factory = aiobt.BehaviorTreeFactory()
    tree = factory.create_tree_from_text(distinct_text(0))
    for index in range(1, 2 * DOCUMENT_CACHE_SIZE):
        factory.create_tree_from_text(distinct_text(index))
    gc.collect()
    names = [node.name for node in tree.iter_nodes()]
    assert names[0] == "Sequence"
    assert len(names) == 8


def test_texts_with_includes_are_not_cached(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An <include> reads a file that may change: such a text is read again every time."""
    monkeypatch.chdir(tmp_path)  # text includes are relative to the working directory
    sub = tmp_path / "sub.xml"
    text = (
        '<root BTCPP_format="4" main_tree_to_execute="Main"><include path="sub.xml"/>'
        '<BehaviorTree ID="Main"><SubTree ID="Sub"/></BehaviorTree></root>'
    )
    factory = aiobt.BehaviorTreeFactory()
    for leaf in ("AlwaysSuccess", "AlwaysFailure"):
        sub.write_text(
            f'<root BTCPP_format="4"><BehaviorTree ID="Sub"><{leaf}/></BehaviorTree></root>'
        )
        tree = factory.create_tree_from_text(text)
        assert [node.registration_id for node in tree.iter_nodes()][-1] == leaf
