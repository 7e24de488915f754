"""Function actions and conditions honour the ports they are registered with (issue 12).

``register_simple_action``/``register_simple_condition`` and the ``@factory.action``/
``@factory.condition`` decorators, with a ``def`` or an ``async def``, read their declared
ports exactly as a node class that declares the same ports: conversion to the port's type,
defaults, and the same error messages.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import anyio.lowlevel
import pytest

import aiobt
from aiobt import (
    BehaviorTreeFactory,
    CoroActionNode,
    NodeStatus,
    PortInfo,
    SyncActionNode,
    input_port,
    output_port,
)

PORTS = (
    input_port("count", int),
    input_port("speed", float, default=1.5),
    input_port("accel", float, default=2),
    input_port("label", str, default="none"),
    output_port("done", int),
)

#: What the registered action read, per port, in order.
Reads = list[tuple[str, object]]


def _read_all(node: Any, names: tuple[str, ...], reads: Reads) -> None:
    for name in names:
        reads.append((name, node.get_input(name)))
    if "done" in node.config.output_ports:
        node.set_output("done", len(names))


def _register(
    kind: str, factory: BehaviorTreeFactory, names: tuple[str, ...], reads: Reads
) -> None:
    """Register ``Act`` as ``kind``; it reads ``names`` and writes ``done`` when given."""

    def sync(node: Any) -> bool:
        _read_all(node, names, reads)
        return True

    async def coroutine(node: Any) -> bool:
        await anyio.lowlevel.checkpoint()  # a real task, RUNNING for a while
        _read_all(node, names, reads)
        return True

    class SyncClass(SyncActionNode):
        ports = PORTS

        def tick(self) -> NodeStatus:
            _read_all(self, names, reads)
            return NodeStatus.SUCCESS

    class CoroClass(CoroActionNode):
        ports = PORTS

        async def run(self) -> object:
            await anyio.lowlevel.checkpoint()
            _read_all(self, names, reads)
            return True

    registrations: dict[str, Callable[[], object]] = {
        "simple-action": lambda: factory.register_simple_action("Act", sync, PORTS),
        "async-action": lambda: factory.register_simple_action("Act", coroutine, PORTS),
        "simple-condition": lambda: factory.register_simple_condition("Act", sync, PORTS),
        "async-condition": lambda: factory.register_simple_condition("Act", coroutine, PORTS),
        "decorator-action": lambda: factory.action("Act", ports=PORTS)(sync),
        "decorator-async-condition": lambda: factory.condition("Act", ports=PORTS)(coroutine),
        "sync-class": lambda: factory.register_node_type("Act", SyncClass),
        "coro-class": lambda: factory.register_node_type("Act", CoroClass),
    }
    registrations[kind]()


FUNCTION_KINDS = [
    "simple-action",
    "async-action",
    "simple-condition",
    "async-condition",
    "decorator-action",
    "decorator-async-condition",
]
ALL_KINDS = [*FUNCTION_KINDS, "sync-class", "coro-class"]


async def _run(kind: str, element: str, names: tuple[str, ...], **entries: object) -> Reads:
    """Run ``element``; ``entries`` are written before the tree is created, so a string stays
    a string entry (the loader does not type an existing entry)."""
    reads: Reads = []
    factory = BehaviorTreeFactory()
    _register(kind, factory, names, reads)
    bb = aiobt.Blackboard.create()
    for key, value in entries.items():
        bb.set(key, value)
    tree = factory.create_tree_from_text(
        f'<root BTCPP_format="4"><BehaviorTree ID="M">{element}</BehaviorTree></root>', bb
    )
    assert await tree.run() is NodeStatus.SUCCESS
    return reads


async def _error(kind: str, element: str, names: tuple[str, ...], **entries: object) -> str:
    with pytest.raises(aiobt.NodeExecutionError) as info:
        await _run(kind, element, names, **entries)
    return str(info.value)


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_blackboard_text_is_converted_to_the_port_type(kind: str) -> None:
    reads = await _run(kind, '<Act count="{n}" done="{d}"/>', ("count",), n="3")
    assert reads == [("count", 3)]
    assert type(reads[0][1]) is int


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_literal_is_converted_to_the_port_type(kind: str) -> None:
    assert await _run(kind, '<Act count="42"/>', ("count",)) == [("count", 42)]


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_defaults_are_used_and_cast_to_the_port_type(kind: str) -> None:
    reads = await _run(kind, '<Act count="1"/>', ("speed", "accel", "label"))
    assert reads == [("speed", 1.5), ("accel", 2.0), ("label", "none")]
    assert type(reads[1][1]) is float


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_output_port_writes_the_entry(kind: str) -> None:
    reads: Reads = []
    factory = BehaviorTreeFactory()
    _register(kind, factory, ("count",), reads)
    tree = factory.create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Act count="5" done="{d}"/>'
        "</BehaviorTree></root>"
    )
    assert await tree.run() is NodeStatus.SUCCESS
    assert tree.root_blackboard().get("d") == 1


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_missing_required_port_has_the_message_of_a_node_class(kind: str) -> None:
    message = await _error(kind, "<Act/>", ("count",))
    assert message == (
        "Exception in node 'Act::1' [Act]: get_input() of node 'Act::1' failed because neither "
        "the manifest nor the XML contain the key: [count]"
    )


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_unconvertible_text_has_the_message_of_a_node_class(kind: str) -> None:
    message = await _error(kind, '<Act count="{n}"/>', ("count",), n="abc")
    assert message == (
        "Exception in node 'Act::1' [Act]: get_input(): Can't convert string [abc] to integer"
    )


@pytest.mark.parametrize("kind", ALL_KINDS)
async def test_undeclared_port_has_the_message_of_a_node_class(kind: str) -> None:
    message = await _error(kind, '<Act count="1"/>', ("cuont",))
    assert message == (
        "Exception in node 'Act::1' [Act]: get_input() of node 'Act::1' failed because the "
        "manifest doesn't contain the key: [cuont]"
    )


@pytest.mark.parametrize("kind", FUNCTION_KINDS)
def test_the_node_sees_its_registered_ports(kind: str) -> None:
    factory = BehaviorTreeFactory()
    _register(kind, factory, (), [])
    tree = factory.create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Act count="1"/></BehaviorTree></root>'
    )
    node = tree.root_node
    assert node.config.manifest_ports == PORTS
    registration = factory.registration("Act")
    assert registration is not None
    assert registration.manifest.ports == PORTS
    assert all(isinstance(p, PortInfo) for p in PORTS)


async def test_class_registered_with_other_ports_reads_those() -> None:
    """``register_node_type(id, cls, ports=...)``: the registered ports win, as in BT.CPP
    (the manifest, not the class, describes the node)."""
    reads: Reads = []

    class Plain(SyncActionNode):
        def tick(self) -> NodeStatus:
            reads.append(("n", self.get_input("n")))
            return NodeStatus.SUCCESS

    factory = BehaviorTreeFactory()
    factory.register_node_type("Plain", Plain, ports=[input_port("n", int, default=9)])
    for element in ('<Plain n="{v}"/>', "<Plain/>"):
        tree = factory.create_tree_from_text(
            f'<root BTCPP_format="4"><BehaviorTree ID="M">{element}</BehaviorTree></root>'
        )
        tree.root_blackboard().set("v", "7")
        assert await tree.run() is NodeStatus.SUCCESS
    assert reads == [("n", 7), ("n", 9)]


async def test_get_input_default_is_returned_when_there_is_no_value() -> None:
    seen: list[object] = []
    factory = BehaviorTreeFactory()

    def probe(node: Any) -> bool:
        seen.append(node.get_input("count", -1))  # not in the XML, no declared default
        seen.append(node.get_input("speed", -1))  # the declared default wins
        return True

    factory.register_simple_action("Probe", probe, PORTS)
    tree = factory.create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Probe/></BehaviorTree></root>'
    )
    assert await tree.run() is NodeStatus.SUCCESS
    seen_empty: list[object] = []

    def empty(node: Any) -> bool:
        seen_empty.append(node.get_input("count", 0))  # {n} declared, never written
        return True

    factory.register_simple_action("Empty", empty, PORTS)
    tree = factory.create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="E"><Empty count="{n}"/></BehaviorTree></root>'
    )
    assert await tree.run() is NodeStatus.SUCCESS
    assert (seen, seen_empty) == ([-1, 1.5], [0])
