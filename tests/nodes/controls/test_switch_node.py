"""Switch2 ... Switch6, tick by tick, and the case comparison
(aiobt/nodes/controls/switch_node.py)."""

from __future__ import annotations

from typing import Any

import pytest

import aiobt
from aiobt.nodes.controls import (
    Switch2Node,
    Switch3Node,
    Switch4Node,
    Switch5Node,
    Switch6Node,
)
from aiobt.nodes.controls.switch_node import check_string_equality
from aiobt.nodes.leaf import SyncActionNode
from aiobt.nodes.tree_node import NodeConfig

from ._helpers import (
    Case,
    Row,
    Script,
    assert_matches_oracle,
    check_rows,
    make_factory,
    oracle_params,
    params,
    wrap,
)

SWITCH2 = (
    '<Switch2 name="sw" variable="{v}" case_1="1" case_2="2">'
    '<Act name="a1"/><Act name="a2"/><Sync name="d"/></Switch2>'
)

CASES: dict[str, Case] = {
    "matching-case-child-is-ticked": (
        SWITCH2,
        {"a1": "S"},
        [
            ("set v='1'", "", "", "sw:I a1:I a2:I d:I"),
            ("tick", "SUCCESS", "a1:start", "sw:I a1:I a2:I d:I"),
        ],
    ),
    "no-matching-case-ticks-the-default": (
        SWITCH2,
        {},
        [
            ("set v='9'", "", "", "sw:I a1:I a2:I d:I"),
            ("tick", "SUCCESS", "d:tick", "sw:I a1:I a2:I d:I"),
        ],
    ),
    "missing-variable-ticks-the-default": (
        SWITCH2,
        {},
        [("tick", "SUCCESS", "d:tick", "sw:I a1:I a2:I d:I")],
    ),
    "running-child-ticked-again": (
        SWITCH2,
        {"a1": "R R F"},
        [
            ("set v='1'", "", "", "sw:I a1:I a2:I d:I"),
            ("tick", "RUNNING", "a1:start", "sw:R a1:R a2:I d:I"),
            ("tick", "RUNNING", "a1:run", "sw:R a1:R a2:I d:I"),
            ("tick", "FAILURE", "a1:run", "sw:I a1:I a2:I d:I"),
        ],
    ),
    "new-case-halts-the-running-child-first": (
        SWITCH2,
        {"a1": "R", "a2": "R"},
        [
            ("set v='1'", "", "", "sw:I a1:I a2:I d:I"),
            ("tick", "RUNNING", "a1:start", "sw:R a1:R a2:I d:I"),
            ("set v='2'", "", "", "sw:R a1:R a2:I d:I"),
            ("tick", "RUNNING", "a1:halt a2:start", "sw:R a1:I a2:R d:I"),
            ("set v='9'", "", "", "sw:R a1:I a2:R d:I"),
            ("tick", "SUCCESS", "a2:halt d:tick", "sw:I a1:I a2:I d:I"),
        ],
    ),
    "skipped-child-gives-skipped": (
        '<Switch2 name="sw" variable="1" case_1="1" case_2="2">'
        '<Sync name="a" _skipIf="true"/><Sync name="b"/><Sync name="d"/></Switch2>',
        {},
        [("tick", "SKIPPED", "", "sw:I a:I b:I d:I")],
    ),
    "skipped-child-leaves-the-others-and-forgets-the-running-one": (
        '<Switch2 name="sw" variable="{v}" case_1="1" case_2="2">'
        '<Act name="a1"/><Sync name="b" _skipIf="true"/><Sync name="d"/></Switch2>',
        {"a1": "R"},
        [
            ("set v='1'", "", "", "sw:I a1:I b:I d:I"),
            ("tick", "RUNNING", "a1:start", "sw:R a1:R b:I d:I"),
            ("set v='2'", "", "", "sw:R a1:R b:I d:I"),
            ("tick", "SKIPPED", "a1:halt", "sw:I a1:I b:I d:I"),
            ("set v='1'", "", "", "sw:I a1:I b:I d:I"),
            ("tick", "RUNNING", "a1:start", "sw:R a1:R b:I d:I"),
        ],
    ),
    "wrong-number-of-children-is-a-logic-error": (
        '<Switch2 name="sw" variable="1" case_1="1" case_2="2"><Sync name="a"/>'
        '<Sync name="b"/></Switch2>',
        {},
        [
            (
                "tick",
                "!Wrong number of children in SwitchNode; must be (num_cases + default)",
                "",
                "",
            )
        ],
    ),
    "halt-halts-the-running-child": (
        SWITCH2,
        {"a2": "R"},
        [
            ("set v='2'", "", "", "sw:I a1:I a2:I d:I"),
            ("tick", "RUNNING", "a2:start", "sw:R a1:I a2:R d:I"),
            ("halt", "", "a2:halt", "sw:I a1:I a2:I d:I"),
            ("set v='1'", "", "", "sw:I a1:I a2:I d:I"),
            ("tick", "SUCCESS", "a1:start", "sw:I a1:I a2:I d:I"),
        ],
    ),
}


@pytest.mark.parametrize(("body", "returns", "rows"), params(CASES))
async def test_switch(body: str, returns: dict[str, str], rows: list[Row]) -> None:
    await check_rows(body, returns, rows)


def _switch3(variable: str) -> str:
    return (
        f'<Switch3 variable="{variable}" case_1="1" case_2="foo" case_3="2.5">'
        '<Sync name="c1"/><Sync name="c2"/><Sync name="c3"/><Sync name="d"/></Switch3>'
    )


#: variable as written in the XML -> the child it selects (spec §9.4 #57).
LITERALS = {
    "1": "c1",
    "01": "c1",
    "1.0": "c1",
    "foo": "c2",
    "2.5": "c3",
    "2.50": "c3",
    "3": "d",
    "x": "d",
    " 1": "d",
    "1abc": "d",
    "+1": "d",
    "": "d",
}
#: Where BT.CPP 4.8.2 differs: its lenient parse accepted numeric prefixes (4.10: #1178).
_PREFIX = "BT.CPP 4.8.2 matched a numeric prefix; 4.10 parses the whole string (#1178)"
LENIENT_IN_4_8 = {
    " 1": _PREFIX,
    "1abc": _PREFIX,
    "+1": "BT.CPP 4.8.2 parsed with stoi, which takes a '+' sign; 4.10's from_chars does not",
}


@pytest.mark.parametrize(("variable", "child"), list(LITERALS.items()), ids=list(LITERALS))
async def test_literal_variable_selects(variable: str, child: str) -> None:
    await check_rows(_switch3(variable), {}, [("tick", "SUCCESS", f"{child}:tick", "*")])


@pytest.mark.parametrize(
    ("value", "child"),
    [("1", "c1"), ("01", "c1"), ("foo", "c2"), ("2.50", "c3"), ("3", "d")],
)
async def test_blackboard_string_variable_selects(value: str, child: str) -> None:
    script = Script()
    tree = make_factory(script).create_tree_from_text(wrap(_switch3("{v}")))
    tree.root_blackboard().set("v", value)
    async with tree:
        assert await tree.tick_exactly_once() is aiobt.NodeStatus.SUCCESS
    assert script.take_log() == f"{child}:tick"


class _Named(SyncActionNode):
    def tick(self) -> aiobt.NodeStatus:
        _TICKED.append(self.name)
        return aiobt.NodeStatus.SUCCESS


_TICKED: list[str] = []


@pytest.mark.parametrize(
    ("value", "child"),
    [(1, "c1"), (2.5, "c3"), (1.0, "c1"), (3, "d")],
    ids=["int", "float", "integral-float", "other-int"],
)
def test_number_in_a_generic_entry_is_compared_as_text(value: object, child: str) -> None:
    """A value that is not a string (a generic entry written from code) is turned into
    text first, as BT.CPP's ``getInput<std::string>`` does."""
    bb = aiobt.Blackboard.create()
    bb.create_entry("v")
    bb.set("v", value)
    cases = {"case_1": "1", "case_2": "foo", "case_3": "2.5"}
    node = Switch3Node("sw", NodeConfig(bb, input_ports={"variable": "{v}", **cases}))
    for name in ("c1", "c2", "c3", "d"):
        node.add_child(_Named(name, NodeConfig(bb)))
    _TICKED.clear()
    assert node.execute_tick() is aiobt.NodeStatus.SUCCESS
    assert [child] == _TICKED


async def test_enum_name_counts_as_its_value() -> None:
    script = Script()
    factory = make_factory(script)
    factory.register_scripting_enum("MANUAL", 2)
    tree = factory.create_tree_from_text(
        wrap(
            '<Switch2 variable="{v}" case_1="1" case_2="MANUAL">'
            '<Sync name="a"/><Sync name="b"/><Sync name="d"/></Switch2>'
        )
    )
    async with tree:
        for value, child in (("2", "b"), ("MANUAL", "b"), ("2.0", "b"), ("1", "a")):
            tree.root_blackboard().set("v", value)
            assert await tree.tick_exactly_once() is aiobt.NodeStatus.SUCCESS
            assert script.take_log() == f"{child}:tick", value


async def test_unreadable_case_is_passed_over() -> None:
    script = Script()
    tree = make_factory(script).create_tree_from_text(
        wrap(
            '<Switch2 variable="7" case_1="{missing}" case_2="7">'
            '<Sync name="a"/><Sync name="b"/><Sync name="d"/></Switch2>'
        )
    )
    async with tree:
        assert await tree.tick_exactly_once() is aiobt.NodeStatus.SUCCESS
    assert script.take_log() == "b:tick"


async def test_switch_does_not_set_itself_running_first() -> None:
    """Unlike the other controls, observers see IDLE -> SUCCESS for a Switch whose child
    completes at once."""
    script = Script()
    tree = make_factory(script).create_tree_from_text(
        wrap(
            '<Switch2 name="sw" variable="1" case_1="1" case_2="2"><Sync/><Sync/><Sync/></Switch2>'
        )
    )
    seen: list[str] = []

    class Recorder(aiobt.StatusChangeLogger):
        def callback(
            self, timestamp: float, node: Any, prev: aiobt.NodeStatus, status: aiobt.NodeStatus
        ) -> None:
            if node.name == "sw":
                seen.append(f"{prev.name}->{status.name}")

    Recorder(tree)
    async with tree:
        await tree.tick_exactly_once()
    assert seen == ["IDLE->SUCCESS", "SUCCESS->IDLE"]


@pytest.mark.parametrize(
    ("cls", "n"),
    [(Switch2Node, 2), (Switch3Node, 3), (Switch4Node, 4), (Switch5Node, 5), (Switch6Node, 6)],
)
async def test_switch_n_has_n_cases_and_a_default(cls: type[aiobt.TreeNode], n: int) -> None:
    registration = aiobt.BehaviorTreeFactory().registration(f"Switch{n}")
    assert registration is not None
    assert registration.node_class is cls
    ports = [(p.name, p.type, p.has_default) for p in registration.manifest.ports]
    assert ports == [("variable", str, False)] + [
        (f"case_{i}", str, False) for i in range(1, n + 1)
    ]
    cases = " ".join(f'case_{i}="{i}"' for i in range(1, n + 1))
    children = "".join(f'<Sync name="c{i}"/>' for i in range(1, n + 2))
    for value in range(1, n + 2):
        await check_rows(
            f'<Switch{n} variable="{value}" {cases}>{children}</Switch{n}>',
            {},
            [("tick", "SUCCESS", f"c{value}:tick", "*")],
        )


@pytest.mark.parametrize(
    ("first", "second", "equal"),
    [
        ("abc", "abc", True),
        ("abc", "abd", False),
        ("1", "01", True),
        ("-1", "-01", True),
        ("1", "1.0", True),
        ("2.5", "2.50", True),
        ("1e3", "1000", True),
        ("1E+3", "1000", True),
        (".5", "0.5", True),
        ("5.", "5", True),
        ("-.5", "-0.5", True),
        ("1.0000001", "1", True),  # within the epsilon of a C float
        ("1.000001", "1", False),
        (" 1", "1", False),
        ("1 ", "1", False),
        ("+1", "1", False),
        ("1abc", "1", False),
        ("1e", "1", False),
        ("0x10", "16", False),
        ("1_0", "10", False),
        ("", "0", False),
        ("inf", "INF", False),  # both are infinity, but inf - inf is nan
        ("nan", "nan", True),  # identical strings
        ("nan", "NaN", False),
        ("1e400", "1e401", False),  # out of range: not numbers
        ("1e-400", "0", False),  # underflow: out of range too
        ("1.5e-310", "1.5e-310", True),
        ("2147483648", "2147483648.0", True),  # beyond int32: compared as reals
        ("9007199254740993", "9007199254740992", True),  # equal as doubles
        ("-2147483648", "-2147483648.0", True),
    ],
)
def test_check_string_equality(first: str, second: str, equal: bool) -> None:
    assert check_string_equality(first, second, {}) is equal
    assert check_string_equality(second, first, {}) is equal


_HUGE = "1" * 5000  # beyond Python's 4,300-digit int() limit


@pytest.mark.parametrize(
    ("first", "second", "equal"),
    [(_HUGE, _HUGE, True), (_HUGE, "0" + _HUGE, False), (_HUGE, "1", False), ("1", _HUGE, False)],
    ids=["identical", "leading-zero", "vs-1", "1-vs"],
)
def test_check_string_equality_huge_numbers_are_no_numbers(
    first: str, second: str, equal: bool
) -> None:
    """Issue 12: a 5,000-digit variable or case raised Python's bare ValueError. Out of
    range, it is no number: only an identical string matches."""
    assert check_string_equality(first, second, {}) is equal


async def test_huge_number_variable_selects_the_default() -> None:
    await check_rows(
        f'<Switch2 variable="{_HUGE}" case_1="1" case_2="0{_HUGE}">'
        '<Sync name="c1"/><Sync name="c2"/><Sync name="d"/></Switch2>',
        {},
        [("tick", "SUCCESS", "d:tick", "*")],
    )


def test_check_string_equality_infinities_never_equal_as_numbers() -> None:
    assert check_string_equality("inf", "infinity", {}) is False
    assert check_string_equality("-inf", "-INF", {}) is False


def test_check_string_equality_with_enums() -> None:
    enums = {"RED": 1, "GREEN": 2}
    assert check_string_equality("RED", "1", enums)
    assert check_string_equality("GREEN", "2.0", enums)
    assert check_string_equality("RED", "RED", enums)
    assert not check_string_equality("RED", "GREEN", enums)
    assert not check_string_equality("RED", "1", {})


@pytest.mark.oracle
@pytest.mark.parametrize(("body", "returns", "steps"), oracle_params(CASES))
async def test_switch_matches_oracle(body: str, returns: dict[str, str], steps: list[str]) -> None:
    await assert_matches_oracle(body, returns, steps)


@pytest.mark.oracle
@pytest.mark.parametrize(
    "variable",
    [
        pytest.param(
            variable,
            id=variable or "empty",
            marks=[pytest.mark.xfail(reason=LENIENT_IN_4_8[variable], strict=True)]
            if variable in LENIENT_IN_4_8
            else [],
        )
        for variable in LITERALS
    ],
)
async def test_literal_matching_matches_oracle(variable: str) -> None:
    await assert_matches_oracle(_switch3(variable), {}, ["tick"])
