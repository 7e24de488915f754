"""Ports of user types: ``aiobt.register_converter`` and the load-time check (issue 12)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pytest

import aiobt
from aiobt import NodeStatus, input_port


@dataclass(frozen=True)
class Pose:
    x: float
    y: float


def parse_pose(text: str) -> Pose:
    x, y = text.split(";")
    return Pose(float(x), float(y))


aiobt.register_converter(Pose, parse_pose)


@dataclass(frozen=True)
class Unregistered:
    """A type nobody registered a converter for."""

    value: str


def _factory(port_type: object, seen: list[Any]) -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()

    @factory.action("Go", ports=[input_port("goal", port_type)])
    def go(node: Any) -> NodeStatus:
        seen.append(node.get_input("goal"))
        return NodeStatus.SUCCESS

    return factory


def _xml(element: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="M">\n{element}</BehaviorTree></root>'


def test_register_converter_is_exported() -> None:
    from aiobt.convert import register_converter

    assert aiobt.register_converter is register_converter
    assert "register_converter" in aiobt.__all__


@pytest.mark.anyio
async def test_literal_of_a_registered_type_is_converted_at_load() -> None:
    seen: list[Any] = []
    tree = _factory(Pose, seen).create_tree_from_text(_xml('<Go goal="1.5;2"/>'))
    assert await tree.run() is NodeStatus.SUCCESS
    assert seen == [Pose(1.5, 2.0)]


@pytest.mark.anyio
async def test_string_entry_is_converted_when_read() -> None:
    seen: list[Any] = []
    bb = aiobt.Blackboard.create()
    bb.set("target", "3;4")
    tree = _factory(Pose, seen).create_tree_from_text(_xml('<Go goal="{target}"/>'), bb)
    assert await tree.run() is NodeStatus.SUCCESS
    assert seen == [Pose(3.0, 4.0)]


@pytest.mark.anyio
async def test_value_of_the_type_in_an_entry_is_passed_as_it_is() -> None:
    seen: list[Any] = []
    bb = aiobt.Blackboard.create()
    bb.set("target", Pose(5, 6))
    tree = _factory(Pose, seen).create_tree_from_text(_xml('<Go goal="{target}"/>'), bb)
    assert await tree.run() is NodeStatus.SUCCESS
    assert seen == [Pose(5, 6)]


def test_bad_literal_is_a_load_error_naming_node_and_port() -> None:
    with pytest.raises(aiobt.PortError) as info:
        _factory(Pose, []).create_tree_from_text(_xml('<Go goal="1;2;3"/>'))
    assert str(info.value) == (
        'line 2, <Go>: The port with name "goal" and value "1;2;3" can not be converted to '
        "Pose (Can't convert string [1;2;3] to Pose: too many values to unpack (expected 2))"
    )


def test_literal_of_a_type_without_converter_is_a_load_error_naming_node_and_port() -> None:
    with pytest.raises(aiobt.PortError) as info:
        _factory(Unregistered, []).create_tree_from_text(_xml('<Go name="go" goal="fast"/>'))
    assert str(info.value) == (
        'line 2, <Go name="go">: The port with name "goal" and value "fast" can not be '
        "converted to Unregistered: no string converter for this type. Register one with "
        "aiobt.register_converter(Unregistered, parse), or pass the value through the "
        "blackboard"
    )


@pytest.mark.anyio
async def test_type_without_converter_still_takes_values_through_the_blackboard() -> None:
    seen: list[Any] = []
    bb = aiobt.Blackboard.create()
    bb.set("v", Unregistered("x"))
    tree = _factory(Unregistered, seen).create_tree_from_text(_xml('<Go goal="{v}"/>'), bb)
    assert await tree.run() is NodeStatus.SUCCESS
    assert seen == [Unregistered("x")]


def test_converter_errors_of_any_kind_become_value_errors() -> None:
    @dataclass(frozen=True)
    class Grid:
        cells: int

    def parse_grid(text: str) -> Grid:
        return Grid(int(text.split("x")[1]))  # IndexError on "5"

    aiobt.register_converter(Grid, parse_grid)
    with pytest.raises(ValueError, match=r"^Can't convert string \[5\] to Grid: list index") as e:
        aiobt.convert.convert_from_string("5", Grid)
    assert isinstance(e.value.__cause__, IndexError)
    assert aiobt.convert.convert_from_string("3x4", Grid) == Grid(4)
