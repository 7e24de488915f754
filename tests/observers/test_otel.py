"""OpenTelemetryObserver with the SDK's in-memory exporter: a span per tree run and per node
run, parented as the tree is, with path, ID, status and halted."""

from __future__ import annotations

from collections.abc import Iterator

import anyio
import pytest

from aiobt import BehaviorTreeFactory, NodeStatus, NodeType, TreeNode

pytest.importorskip("opentelemetry.sdk")
import anyio.lowlevel
from opentelemetry import trace
from opentelemetry.sdk.trace import ReadableSpan, TracerProvider
from opentelemetry.sdk.trace.export import SimpleSpanProcessor
from opentelemetry.sdk.trace.export.in_memory_span_exporter import (
    InMemorySpanExporter,
)

from aiobt.observers.otel import OpenTelemetryObserver

XML = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="seq">
      <Act name="first"/>
      <SubTree ID="Sub" name="sub"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Fallback name="fb"><AlwaysFailure name="no"/><Act name="second"/></Fallback>
  </BehaviorTree>
</root>"""


@pytest.fixture
def exporter() -> Iterator[tuple[TracerProvider, InMemorySpanExporter]]:
    memory = InMemorySpanExporter()
    provider = TracerProvider()
    provider.add_span_processor(SimpleSpanProcessor(memory))
    yield provider, memory
    provider.shutdown()


def _factory() -> BehaviorTreeFactory:
    factory = BehaviorTreeFactory()

    async def act(node: TreeNode) -> None:
        await anyio.lowlevel.checkpoint()

    async def hang(node: TreeNode) -> None:
        await anyio.sleep_forever()

    factory.register_simple_action("Act", act)
    factory.register_simple_action("Hang", hang)
    return factory


def _tree_of(spans: tuple[ReadableSpan, ...]) -> list[tuple[str, str | None, object, object]]:
    """``(name or path, parent's name or path, status, halted)`` per span, in end order."""
    label = {
        s.context.span_id: str((s.attributes or {}).get("aiobt.node.path", s.name)) for s in spans
    }
    out: list[tuple[str, str | None, object, object]] = []
    for span in spans:
        attributes = span.attributes or {}
        parent = label.get(span.parent.span_id) if span.parent is not None else None
        status = attributes.get("aiobt.node.status", attributes.get("aiobt.tree.status"))
        halted = attributes.get("aiobt.node.halted", attributes.get("aiobt.tree.halted"))
        out.append((label[span.context.span_id], parent, status, halted))
    return out


async def test_spans_follow_the_tree_structure(
    exporter: tuple[TracerProvider, InMemorySpanExporter],
) -> None:
    provider, memory = exporter
    tree = _factory().create_tree_from_text(XML)
    observer = OpenTelemetryObserver(tree, tracer_provider=provider)
    assert await tree.tick_while_running() is NodeStatus.SUCCESS
    observer.close()
    assert _tree_of(memory.get_finished_spans()) == [
        ("first", "seq", "SUCCESS", False),
        ("sub/no", "sub/fb", "FAILURE", False),
        ("sub/second", "sub/fb", "SUCCESS", False),
        ("sub/fb", "sub", "SUCCESS", False),
        ("sub", "seq", "SUCCESS", False),
        ("seq", "tree Main", "SUCCESS", False),
        ("tree Main", None, "SUCCESS", False),
    ]
    span = memory.get_finished_spans()[0]
    assert span.name == "Act"
    assert dict(span.attributes or {}) == {
        "aiobt.node.path": "first",
        "aiobt.node.id": "Act",
        "aiobt.node.name": "first",
        "aiobt.node.uid": 2,
        "aiobt.node.kind": "Action",
        "aiobt.node.status": "SUCCESS",
        "aiobt.node.halted": False,
    }
    assert span.start_time is not None and span.end_time is not None
    assert span.start_time <= span.end_time


async def test_each_run_is_a_tree_span_and_halts_are_marked(
    exporter: tuple[TracerProvider, InMemorySpanExporter],
) -> None:
    provider, memory = exporter
    tree = _factory().create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="H"><Sequence name="s"><Act name="a"/>'
        '<Hang name="h"/></Sequence></BehaviorTree></root>'
    )
    observer = OpenTelemetryObserver(tree, tracer_provider=provider)
    hang = next(node for node in tree.iter_nodes() if node.name == "h")
    async with tree:
        for _ in range(2):
            for _ in range(50):  # a few ticks: the first action's task ends, Hang starts
                await tree.tick_once()
                if hang.status is NodeStatus.RUNNING:
                    break
                await anyio.sleep(0.001)
            assert hang.status is NodeStatus.RUNNING
            await tree.halt_tree()
    observer.close()
    spans = _tree_of(memory.get_finished_spans())
    assert spans.count(("h", "s", "IDLE", True)) == 2
    assert spans.count(("tree H", None, "IDLE", True)) == 2
    assert len(spans) == 8


async def test_kinds_pick_the_spans_and_parents_skip_the_others(
    exporter: tuple[TracerProvider, InMemorySpanExporter],
) -> None:
    provider, memory = exporter
    tree = _factory().create_tree_from_text(XML)
    OpenTelemetryObserver(tree, tracer_provider=provider, kinds={NodeType.ACTION})
    await tree.tick_while_running()
    assert [(name, parent) for name, parent, _, _ in _tree_of(memory.get_finished_spans())] == [
        ("first", "tree Main"),
        ("sub/no", "tree Main"),
        ("sub/second", "tree Main"),
        ("tree Main", None),
    ]


async def test_tree_spans_are_children_of_the_current_span(
    exporter: tuple[TracerProvider, InMemorySpanExporter],
) -> None:
    provider, memory = exporter
    tracer = provider.get_tracer("service")
    with tracer.start_as_current_span("request") as request:
        tree = _factory().create_tree_from_text(XML)
        OpenTelemetryObserver(tree, tracer_provider=provider, failure_is_error=True)
    await tree.tick_while_running()
    spans = {s.name: s for s in memory.get_finished_spans()}
    assert spans["tree Main"].parent is not None
    assert spans["tree Main"].parent.span_id == request.get_span_context().span_id
    failed = next(s for s in memory.get_finished_spans() if s.name == "AlwaysFailure")
    assert failed.status.status_code is trace.StatusCode.ERROR
