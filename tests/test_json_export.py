"""Blackboard JSON: BT.CPP's export of the probe (golden export_tree.json) byte for byte, the
value table, custom types, and an import that assigns blackboards by instance name."""

from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass
from typing import Any

import pytest

import aiobt
from aiobt import BlackboardError, JSONConversionError, NodeStatus
from aiobt.blackboard import EMPTY, Blackboard
from aiobt.json_export import (
    JsonExporter,
    default_exporter,
    export_blackboard_to_json,
    export_tree_to_json,
    import_blackboard_from_json,
    import_tree_from_json,
    register_json_type,
)
from tests.golden import Pose2D, golden, probe_tree, run_probe

pytestmark = pytest.mark.anyio


@pytest.fixture
def exporter() -> JsonExporter:
    exporter = JsonExporter()
    exporter.register_type(Pose2D)
    return exporter


def _dump(value: Any) -> str:
    """nlohmann's dump(2): what the probe wrote."""
    return json.dumps(value, indent=2, sort_keys=True, ensure_ascii=False)


async def test_tree_export_matches_btcpp(exporter: JsonExporter) -> None:
    tree = probe_tree()
    await run_probe(tree)
    assert _dump(export_tree_to_json(tree, exporter)) == golden("export_tree.json")


async def test_tree_snapshot_round_trips(exporter: JsonExporter) -> None:
    tree = probe_tree()
    await run_probe(tree)
    snapshot = json.loads(_dump(export_tree_to_json(tree, exporter)))
    fresh = probe_tree()
    import_tree_from_json(snapshot, fresh, exporter)
    bb = fresh.root_blackboard()
    assert bb.get("pose") == Pose2D(1.5, -2.0)
    assert (bb.get("counter"), bb.get("flag"), bb.get("label")) == (1, 1.0, "hi")
    assert export_tree_to_json(fresh, exporter) == snapshot


TWO_BLACKBOARDS = """
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree"><SubTree ID="Child" name="A_child"/></BehaviorTree>
  <BehaviorTree ID="Child"><AlwaysSuccess/></BehaviorTree>
</root>
"""


def test_import_assigns_blackboards_by_name_not_by_sorted_order() -> None:
    """BT.CPP 4.10 imports {"A_child": {"y": 2}, "MainTree": {"x": 1}} swapped: A_child is
    first alphabetically, but the main tree is its first blackboard."""
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(TWO_BLACKBOARDS)
    import_tree_from_json({"A_child": {"y": 2}, "MainTree": {"x": 1}}, tree)
    assert export_tree_to_json(tree) == {"MainTree": {"x": 1}, "A_child": {"y": 2}}


def test_import_refuses_unknown_blackboards() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(TWO_BLACKBOARDS)
    with pytest.raises(JSONConversionError) as error:
        import_tree_from_json({"B_child": {}, "MainTree": None}, tree)
    assert str(error.value) == (
        "the snapshot names blackboards the tree does not have: 'B_child' "
        "(the tree has: 'MainTree', 'A_child')"
    )
    with pytest.raises(JSONConversionError) as error:
        import_tree_from_json([], tree)
    assert str(error.value) == "a tree is imported from a JSON object (got list)"


class Color(enum.IntEnum):
    RED = 1


@pytest.mark.parametrize(
    ("value", "data"),
    [
        ("text", "text"),
        (3, 3),
        (2.5, 2.5),
        (True, True),
        (NodeStatus.FAILURE, 3),
        (Color.RED, 1),
        ([1, 2], [1, 2]),
        ((1.5, "a"), [1.5, "a"]),
        ({"k": [True]}, {"k": [True]}),
        (Pose2D(1.0, 2.0), {"__type": "Pose2D", "x": 1.0, "y": 2.0}),
        ([Pose2D(0.0, 1.0)], [{"__type": "Pose2D", "x": 0.0, "y": 1.0}]),
        (math.nan, None),
        (math.inf, None),
        (None, None),
        (EMPTY, None),
        (object(), None),
        ({1: "not a string key"}, None),
    ],
)
def test_values_to_json(exporter: JsonExporter, value: object, data: Any) -> None:
    assert exporter.to_json(value) == data


@pytest.mark.parametrize(
    ("data", "value"),
    [
        ("text", "text"),
        (3, 3),
        (2.5, 2.5),
        (False, False),
        ([1, "a"], [1, "a"]),
        ({"plain": 1}, {"plain": 1}),
        ({"__type": "Pose2D", "x": 1.0, "y": 2.0}, Pose2D(1.0, 2.0)),
        ([{"__type": "Pose2D", "x": 0.0, "y": 1.0}], [Pose2D(0.0, 1.0)]),
        (None, EMPTY),
    ],
)
def test_values_from_json(exporter: JsonExporter, data: Any, value: object) -> None:
    assert exporter.from_json(data) == value


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"__type": 7}, "Invalid '__type' (must be string)"),
        ({"__type": "Pose3D"}, "Type not found in registered list: 'Pose3D' (registered: Pose2D)"),
        ({"__type": "Pose2D", "x": 1.0}, "cannot build a Pose2D from ['x']: "),
    ],
)
def test_bad_json_values(exporter: JsonExporter, data: Any, message: str) -> None:
    with pytest.raises(JSONConversionError) as error:
        exporter.from_json(data)
    assert str(error.value).startswith(message)


def test_blackboard_export_is_local_and_null_when_empty() -> None:
    parent = Blackboard.create()
    parent.set("a", 1)
    child = Blackboard.create(parent)
    child.add_subtree_remapping("x", "a")
    assert export_blackboard_to_json(child) is None
    child.create_entry("never_written")
    assert export_blackboard_to_json(child) == {"never_written": None}
    assert export_blackboard_to_json(parent) == {"a": 1}


def test_blackboard_import_creates_writes_and_empties() -> None:
    bb = Blackboard.create()
    bb.set("n", 1)
    bb.set("gone", "x")
    import_blackboard_from_json({"n": 2.0, "s": "new", "gone": None, "fresh": None}, bb)
    assert bb.get("n") == 2 and isinstance(bb.get("n"), int)  # the entry's type rules
    assert bb.get("s") == "new"
    assert bb.get_entry("gone").value is EMPTY  # type: ignore[union-attr]
    assert bb.get_entry("fresh") is not None


def test_blackboard_import_errors_name_the_entry(exporter: JsonExporter) -> None:
    bb = Blackboard.create()
    bb.set("n", 1)
    with pytest.raises(BlackboardError):
        import_blackboard_from_json({"n": "abc"}, bb)
    with pytest.raises(JSONConversionError) as error:
        import_blackboard_from_json({"p": {"__type": "Nope"}}, bb, exporter)
    assert str(error.value) == (
        "blackboard entry [p]: Type not found in registered list: 'Nope' (registered: Pose2D)"
    )
    with pytest.raises(JSONConversionError) as error:
        import_blackboard_from_json([1], bb)
    assert str(error.value) == "a blackboard is imported from a JSON object (got list)"


class Celsius:
    def __init__(self, degrees: float) -> None:
        self.degrees = degrees

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Celsius) and other.degrees == self.degrees

    __hash__ = None  # type: ignore[assignment]


def test_custom_type_with_functions() -> None:
    exporter = JsonExporter()
    exporter.register_type(
        Celsius,
        "temperature",
        to_json=lambda c: {"deg": c.degrees},
        from_json=lambda data: Celsius(data["deg"]),
    )
    assert exporter.to_json(Celsius(21.5)) == {"__type": "temperature", "deg": 21.5}
    assert exporter.from_json({"__type": "temperature", "deg": 3.0}) == Celsius(3.0)
    assert exporter.type_names == ["temperature"]


def test_registration_errors() -> None:
    exporter = JsonExporter()
    with pytest.raises(JSONConversionError) as error:
        exporter.register_type(Celsius)
    assert str(error.value) == (
        "register_type(Celsius): give to_json and from_json (only a dataclass has default ones)"
    )

    @dataclass
    class Other:
        x: int

    exporter.register_type(Pose2D)
    with pytest.raises(JSONConversionError) as error:
        exporter.register_type(Other, "Pose2D")
    assert str(error.value) == "the JSON type name 'Pose2D' is already registered for Pose2D"


def test_default_exporter() -> None:
    @dataclass
    class OnlyForThisTest:
        v: int

    register_json_type(OnlyForThisTest, "aiobt_test::OnlyForThisTest")
    bb = Blackboard.create()
    bb.set("o", OnlyForThisTest(4))
    assert export_blackboard_to_json(bb) == {"o": {"__type": "aiobt_test::OnlyForThisTest", "v": 4}}
    assert "aiobt_test::OnlyForThisTest" in default_exporter.type_names
