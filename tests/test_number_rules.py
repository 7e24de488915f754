"""One table of BT.CPP's number rules, checked through every place that applies them.

The rules live in ``aiobt/convert.py``; a number reaches a typed destination four ways, and
all four must agree with the table:

* ``cast_value``, the rule itself;
* a port read: a node's ``int``/``float``/``bool``/``str`` input port reading ``{x}``;
* a blackboard write: ``bb.set`` into an entry that already holds a value of the type;
* a script assignment into such an entry (``n := x``).

Each row is ``(value, target, expected)``; ``expected`` is the converted value, or the start
of the error message (``Err``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

import aiobt
from aiobt import Blackboard, BlackboardError, NodeStatus, ScriptError, SyncActionNode
from aiobt.convert import cast_value
from aiobt.script import parse_script


@dataclass(frozen=True)
class Err:
    """An expected error: the message contains ``text``."""

    text: str


INVALID = Err("Invalid floating point to integer conversion")
OUTSIDE = Err("Value outside the int64 range")
PRECISION = Err("Loss of precision when converting a large integer number to floating point")

ROWS: list[tuple[object, type, object]] = [
    (2.0, int, 2),
    (-7.0, int, -7),
    (2.5, int, INVALID),
    (1e20, int, INVALID),  # the double is integral, but beyond int64
    (-1e20, int, INVALID),
    (9.2e18, int, 9200000000000000000),
    (math.nan, int, INVALID),
    (math.inf, int, INVALID),
    (2**63 - 1, int, 2**63 - 1),
    (-(2**63), int, -(2**63)),
    (2**63, int, OUTSIDE),
    (2**70, int, OUTSIDE),
    (True, int, 1),
    (3, float, 3.0),
    (2**53 - 1, float, 9007199254740991.0),
    (2**53, float, PRECISION),
    (-(2**53), float, PRECISION),
    (1.5, float, 1.5),
    (1.5, bool, True),
    (0.0, bool, False),
    (math.nan, bool, True),
    (-1.0, bool, Err("Value is negative and can't be converted to unsigned")),
    (0, bool, False),
    (1, bool, True),
    (2, bool, Err("Implicit casting to bool is not allowed")),
    (3.0, str, "3"),
    (1.5, str, "1.5"),
    (7, str, "7"),
]
#: Rows a typed entry can hold a value for (bb.set and scripts convert into int and float).
ENTRY_ROWS = [row for row in ROWS if row[1] in (int, float)]
#: Scripts read what the blackboard holds, and it holds no int beyond int64 (see below).
SCRIPT_ROWS = [row for row in ENTRY_ROWS if row[2] is not OUTSIDE]
#: A value of each target type, for the entry that receives the write.
ZERO: dict[type, object] = {int: 0, float: 0.0}


def _ids(rows: list[tuple[object, type, object]]) -> list[str]:
    return [f"{value!r}->{target.__name__}" for value, target, _ in rows]


def _same(actual: object, expected: object) -> bool:
    if isinstance(expected, float) and math.isnan(expected):
        return isinstance(actual, float) and math.isnan(actual)
    return actual == expected and type(actual) is type(expected)


@pytest.mark.parametrize(("value", "target", "expected"), ROWS, ids=_ids(ROWS))
def test_cast_value(value: object, target: type, expected: object) -> None:
    if isinstance(expected, Err):
        with pytest.raises(ValueError, match=f"^{expected.text}"):
            cast_value(value, target)
    else:
        assert _same(cast_value(value, target), expected)


class _Reader(SyncActionNode):
    """Reads port ``p`` (declared per test, at registration) into ``READ``."""

    def tick(self) -> NodeStatus:
        READ.append(self.get_input("p"))
        return NodeStatus.SUCCESS


READ: list[object] = []


@pytest.mark.anyio
@pytest.mark.parametrize(("value", "target", "expected"), ROWS, ids=_ids(ROWS))
async def test_port_read(value: object, target: type, expected: object) -> None:
    READ.clear()
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Reader", _Reader, ports=[aiobt.input_port("p", target)])
    bb = Blackboard.create()
    bb.create_entry("x").value = value  # an untyped entry, as a script makes it
    tree = factory.create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Reader p="{x}"/></BehaviorTree></root>', bb
    )
    async with tree:
        if isinstance(expected, Err):
            with pytest.raises(aiobt.NodeExecutionError) as info:
                await tree.tick_exactly_once()
            assert isinstance(info.value.__cause__, BlackboardError)
            assert str(info.value.__cause__).startswith(
                f"get_input() of node 'Reader::1' port [p]: {expected.text}"
            )
        else:
            await tree.tick_exactly_once()
            assert _same(READ[0], expected)


@pytest.mark.parametrize(("value", "target", "expected"), ENTRY_ROWS, ids=_ids(ENTRY_ROWS))
def test_blackboard_write(value: object, target: type, expected: object) -> None:
    """``set`` refuses first, with the type lock, a number of another type that does not fit
    (BT.CPP ``isCastingSafe``); the rest goes through the table's rule."""
    bb = Blackboard.create()
    bb.set("n", ZERO[target])
    if isinstance(expected, Err):
        with pytest.raises(BlackboardError) as info:
            bb.set("n", value)
        assert str(info.value).startswith(
            (
                f"Blackboard::set(n): {expected.text}",
                "Blackboard::set(n): once declared, the type of a port shall not change.",
            )
        )
        assert _same(bb.get("n"), ZERO[target])
    else:
        bb.set("n", value)
        assert _same(bb.get("n"), expected)


@pytest.mark.parametrize(("value", "target", "expected"), SCRIPT_ROWS, ids=_ids(SCRIPT_ROWS))
def test_script_assignment(value: object, target: type, expected: object) -> None:
    bb = Blackboard.create()
    bb.set("n", ZERO[target])
    bb.create_entry("x").value = value
    script = parse_script("n := x")
    if isinstance(expected, Err):
        with pytest.raises(ScriptError, match=r"^Error assigning a value to entry \[n\]"):
            script(bb)
        assert _same(bb.get("n"), ZERO[target])
    else:
        script(bb)
        assert _same(bb.get("n"), expected)


class TestInt64OnTheBlackboard:
    """An ``int`` is an int64 wherever it is stored: the first write is checked like the rest."""

    @pytest.mark.parametrize(
        "value", [2**63, -(2**63) - 1, 2**70, 10**5000], ids=["2**63", "-2**63-1", "2**70", "huge"]
    )
    def test_every_write_of_a_too_large_int_is_refused(self, value: int) -> None:
        bb = Blackboard.create()
        for _ in range(2):
            with pytest.raises(BlackboardError, match=r"^Blackboard::set\(v\): Value outside"):
                bb.set("v", value)
            assert "v" not in bb
        bb.create_entry("g")  # an untyped entry
        with pytest.raises(BlackboardError, match=r"^Blackboard::set\(g\): Value outside"):
            bb.set("g", value)

    def test_huge_int_is_described_not_printed(self) -> None:
        with pytest.raises(BlackboardError) as info:
            Blackboard.create().set("v", 10**5000)
        assert str(info.value) == (
            "Blackboard::set(v): Value outside the int64 range: <an integer of 16610 bits>"
        )

    def test_int64_limits_are_accepted(self) -> None:
        bb = Blackboard.create()
        bb.set("a", 2**63 - 1)
        bb.set("b", -(2**63))
        bb.set("c", True)
        assert (bb.get("a"), bb.get("b"), bb.get("c")) == (2**63 - 1, -(2**63), True)


@pytest.mark.anyio
async def test_script_double_beyond_int64_is_refused_by_an_int_port() -> None:
    """The defect of issue 12: ``x := 1e20`` then an int port reading ``{x}`` got 10**20
    (here Repeat would have run 10**20 cycles); it is unreadable, as in BT.CPP."""
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence>'
        '<Script code="x := 1e20"/><Repeat num_cycles="{x}"><AlwaysSuccess/></Repeat>'
        "</Sequence></BehaviorTree></root>"
    )
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert str(info.value) == (
        "Exception in node 'Repeat::3' [Repeat]: Missing parameter [num_cycles] in RepeatNode"
    )
