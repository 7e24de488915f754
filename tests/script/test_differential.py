"""Scripts run by aiobt and by BT.CPP 4.8.2 (behaviortreepy) must agree.

Each script runs as ``<Script code="..."/>`` in a one-node tree; the result is the entry ``r``
read back from the blackboard. Numbers compare numerically (BT.CPP 4.8 stores ``true`` as an
int, aiobt as a double, like 4.10), strings exactly, and an error (at load or tick time)
matches any error.

Where 4.8.2 differs from 4.10 (spec §0.1, §2.10) or where aiobt differs on purpose
(docs/differences.md), the case sits in ``KNOWN_DIFFERENCES`` with the reason and
aiobt's expected result; the test checks both that aiobt gives it and that the oracle still
differs. The Hypothesis strategies stay out of those areas: every binary operation is
parenthesised (4.8 has right-associative ``-`` and ``/`` and precedence "groups"), ``..`` only
joins strings (number formatting differs), ``~`` never sees NaN (undefined behaviour in C++),
and assignment sequences never start from ``true``/``false``.
"""

from __future__ import annotations

import math
import re
from typing import Any
from xml.sax.saxutils import quoteattr

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aiobt.blackboard import EMPTY, Blackboard
from aiobt.errors import ScriptError, ScriptSyntaxError
from aiobt.script import parse_script

bt: Any = pytest.importorskip("behaviortreepy")

pytestmark = pytest.mark.oracle

Outcome = tuple[str, object]  # ("error", message) or ("value", value)

_FACTORY = bt.BehaviorTreeFactory()


def btcpp(code: str) -> Outcome:
    """Run ``code`` in BT.CPP 4.8.2 and read ``r``."""
    xml = (
        '<root BTCPP_format="4"><BehaviorTree ID="Main">'
        f"<Script code={quoteattr(code)}/></BehaviorTree></root>"
    )
    try:
        tree = _FACTORY.create_tree_from_text(xml)
        tree.tick_once()
    except Exception as exc:  # RuntimeError, and IndexError for std::out_of_range
        return ("error", str(exc))
    bb = tree.root_blackboard()
    if "r" not in bb.get_keys():
        return ("error", "no r")
    try:
        text = bb.get_string("r")
    except RuntimeError as exc:  # empty
        return ("error", str(exc))
    try:
        bb.get_bool("r")
    except RuntimeError as exc:
        if "std::string" in str(exc):
            return ("value", text)
    if re.fullmatch(r"-?[0-9]+", text):
        return ("value", int(text))
    return ("value", float(bb.get_double("r")))


def aiobt(code: str) -> Outcome:
    """Run ``code`` in aiobt and read ``r``."""
    bb = Blackboard.create()
    try:
        parse_script(code)(bb)
    except (ScriptError, ScriptSyntaxError) as exc:
        return ("error", str(exc))
    entry = bb.get_entry("r")
    if entry is None or entry.value is EMPTY:
        return ("error", "no r")
    return ("value", entry.value)


def agree(ours: Outcome, theirs: Outcome) -> bool:
    if ours[0] == "error" or theirs[0] == "error":
        return ours[0] == theirs[0]
    a, b = ours[1], theirs[1]
    if isinstance(a, str) or isinstance(b, str):
        return isinstance(a, str) and isinstance(b, str) and a == b
    assert isinstance(a, (int, float))
    assert isinstance(b, (int, float))
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b or math.isclose(a, b, rel_tol=1e-12)


def check(code: str) -> None:
    ours, theirs = aiobt(code), btcpp(code)
    assert agree(ours, theirs), f"{code!r}: aiobt {ours!r}, BT.CPP 4.8.2 {theirs!r}"


SETUP = "x := 3; z := 2.5; n := 0; s := 'abc'; t := '10'; "

# Hand-written scripts on which aiobt and BT.CPP 4.8.2 agree.
AGREE: list[str] = [
    # literals
    "r := 3",
    "r := -3",
    "r := 2.5",
    "r := 0x1F",
    "r := 0XfF",
    "r := 1e3",
    "r := 1.5e-1",
    "r := 'abc'",
    "r := ''",
    'r := "dq"',
    "r := true",
    "r := false",
    "r := 99999999999999999999",
    "r := .5",
    "r := 5.",
    "r := 3foo",
    "r := 1e400",
    # arithmetic
    "r := 1+2",
    "r := 7/2",
    "r := 7/0",
    "r := -7/0",
    "r := 0/0",
    "r := 2+3*4",
    "r := (2+3)*4",
    "r := -2*3",
    "r := - -3",
    "r := 2*3/4",
    "r := 10 - 3",
    "r := 1e308 * 10",
    "r := 9223372036854775807 + 1",
    "r := 9007199254740991 + 0",
    "r := 9007199254740992 + 0",
    "r := -true",
    "r := true + true",
    "r := 'a' + 'b'",
    "r := 'a' + 1",
    "r := 'a' - 'b'",
    "r := 'a' * 2",
    "r := 1 / 'a'",
    # bitwise
    "r := 6|3&5",
    "r := 1|2",
    "r := 5&3",
    "r := 5^3",
    "r := ~0",
    "r := ~5",
    "r := ~1.5",
    "r := ~(-1.5)",
    "r := ~(1/0)",
    "r := 1.5|1",
    "r := 3.0|1",
    "r := 'a'|1",
    "r := 6 & 3 == 2",
    "r := 1 | 2 < 3",
    "r := 0 || 1 && 0",
    # logic
    "r := 1 && 0",
    "r := 1 || 0",
    "r := 2 && 1",
    "r := 0.5 && 1",
    "r := 'a' && 1",
    "r := (0/0) && 1",
    "r := -(0/0) && 1",
    "r := -1.0 && 1",
    "r := 1 || -0.5",
    "r := -0.0 && 1",
    "r := (0-1) && 1",
    "r := !true",
    "r := !!2",
    "r := !2.5",
    "r := !(0/0)",
    "r := !'a'",
    "r := -'a'",
    # comparisons
    "r := 1<2<3",
    "r := 3>2>1",
    "r := 1<2<1",
    "r := 1==1.0",
    "r := 1==1.00000001",
    "r := 1 == 1.000001",
    "r := 0.1+0.2==0.3",
    "r := 'abc'<'abd'",
    "r := 'b' > 'abc'",
    "r := 'abc' == 'abc '",
    "r := '10'==10",
    "r := 10=='10'",
    "r := 'abc'==1",
    "r := '1abc'==1",
    "r := 'true'==1",
    "r := '1e3' == 1000",
    "r := 'inf' > 1",
    "r := 1 < 2 == 1",
    "r := 1+1==2",
    "r := (0/0) < 1",
    "r := (0/0) >= 1",
    "r := (0/0) == (0/0)",
    "r := 1/0 == 1/0",
    "r := 1 + 2 < 4 == 1",
    "r := 'a' < 'b' == 1",
    "r := (1 == 1) == 1",
    # ternary
    "r := true ? 1 : 2",
    "r := 0 ? 'y' : 'n'",
    "r := 'x' ? 1 : 2",
    "r := '' ? 1 : 2",
    "r := '1' ? 1 : 2",
    "r := (0/0) ? 1 : 2",
    "r := (1 ? 2 : 3) ? 4 : 5",
    "r := 1 ? (0 ? 1 : 2) : 3",
    "r := 1 ? (x := 5) : 3",
    # concatenation of strings and ints
    "r := 'a'..'b'",
    "r := 'a'..1",
    "r := 'a' .. 'b' .. 'c'",
    # names and assignments
    "r := a1_b",
    "r := (x := 3) + 1",
    "x := 1; r := x",
    "@g := 5; r := @g",
    "_p := 2; r := _p * 2",
    "r = 5",
    "r += 1",
    "r := r + 1",
    "r := 5; r = 2.0",
    "r := 5; r = 2.5",
    "r := 5.0; r = 2",
    "r := 's'; r = 5",
    "r := 's'; r := 5",
    "r := 5; r := '7'",
    "r := 5; r := 'x'",
    "r := 5; r = 'true'",
    "r := 5; r += 1",
    "r := 5; r -= 1",
    "r := 5; r *= 2",
    "r := 5; r /= 2",
    "r := 4; r /= 2",
    "r := 5.0; r /= 2",
    "r := 'a'; r += 'b'",
    "r := 'a'; r += 1",
    "r := 'a'; r -= 'b'",
    "r := 5; r += '1'",
    "r := 1; r += 0.5",
    "r := 5.5; r += 'x'",
    "'hello' = 'world'",
    "r := 3 % 2",
    "r := (1,2)",
    "r := 1.2.3",
    "r := a.b",
    "r := 0x",
    "r := ",
    ";r := 1",
    "r := (1",
    "x := 2; r := x ? 1 : 2",
    "x := 1; r := x && 1",
    "x := 2; r := x && 1",
    "x := 3; y := x * 2; r := y - x",
    "s := 'ab'; r := s + 'c'",
    "r := 7; r := r < 10",
    "r := 7.5; r := r < 10",
]


@pytest.mark.parametrize("code", AGREE)
def test_agrees_with_btcpp(code: str) -> None:
    check(code)


# (script, aiobt's result, why BT.CPP 4.8.2 gives something else)
KNOWN_DIFFERENCES: list[tuple[str, Outcome, str]] = [
    ("r := 5-2+1", ("value", 4.0), "4.8 bug #1029: right-associative '-'; 4.10 is left"),
    ("r := 10-3-2", ("value", 5.0), "4.8 bug #1029: right-associative '-'"),
    ("r := 12/3/2", ("value", 2.0), "4.8 bug #1029: right-associative '/'"),
    ("r := 2-1-1 == 0", ("value", 1.0), "4.8 bug #1029: right-associative '-'"),
    ("r := 2-3*4-5", ("value", -15.0), "4.8 bug #1029: right-associative '-'"),
    ("r := 'a' .. 1.5", ("value", "a1.5"), "aiobt prints numbers without %f"),
    ("r := (1+2) .. 'x'", ("value", "3x"), "aiobt prints numbers without %f"),
    ("r := 'a' .. 'b' .. 3.5", ("value", "ab3.5"), "aiobt prints numbers without %f"),
    ("r := 1+2 .. 'x'", ("value", "3x"), "4.8 grammar groups; 4.10 precedence table"),
    ("r := 1 .. 2", ("value", "12"), "aiobt joins two numbers; 4.8 rejects '1..', 4.10 empty"),
    ("r := 1..'a'", ("value", "1a"), "4.8 rejects '1..' (integer suffix); 4.10 concatenates"),
    ("a := 1 b := 2 r := 3", ("value", 3), "4.10 accepts statements without ';'"),
    ("r := 1;", ("value", 1), "4.10 accepts a trailing ';'"),
    ("r := 1;;;", ("value", 1), "4.10 accepts repeated ';'"),
    ("r := y := 2", ("value", 2), "4.10 accepts chained assignments"),
    ("r := 0 ? 2 : 0 ? 3 : 4", ("value", 4), "4.10 accepts chained ternaries"),
    ("r := 1 ? 2 : 0 ? 3 : 4", ("value", 2), "4.10 accepts chained ternaries"),
    ("r := ~(0/0)", ("error", "Number out of range"), "NaN to int64 is undefined in C++"),
    ("r := 1e-310", ("value", 1e-310), "4.8 parses reals with stod (ERANGE on denormals)"),
    ("r := true; r = 2.5", ("value", 2.5), "true is a double in 4.10, an int in 4.8"),
    ("r := 1 || 0 && 0", ("value", 1.0), "4.8 gives && and || the same precedence"),
    ("r := ' 1' == 1", ("error", "string to number"), "the 4.8 wheel parses with stod"),
    ("r := ' 1' < 2", ("error", "string to number"), "the 4.8 wheel parses with stod"),
]


@pytest.mark.parametrize(
    ("code", "expected", "known_difference"),
    KNOWN_DIFFERENCES,
    ids=[code for code, _, _ in KNOWN_DIFFERENCES],
)
def test_known_difference(code: str, expected: Outcome, known_difference: str) -> None:
    ours = aiobt(code)
    if expected[0] == "error":
        assert ours[0] == "error"
        assert str(expected[1]) in str(ours[1])
    else:
        assert agree(ours, expected)
        assert type(ours[1]) is type(expected[1])
    theirs = btcpp(code)
    assert not agree(ours, theirs), f"no longer a difference ({known_difference}): {theirs!r}"


# -- generated expression trees -------------------------------------------------------------

_NUM_LEAVES = st.sampled_from(
    ["0", "1", "2", "3", "7", "10", "0.5", "2.5", "1e3", "0x1F", "true", "false", "x", "z", "n"]
)
_STR_LEAVES = st.sampled_from(["'a'", "'abc'", "'10'", "'1.5'", "''", '"dq"', "s", "t", "'true'"])
_ARITH = st.sampled_from(["+", "-", "*", "/"])
_BITWISE = st.sampled_from(["&", "|", "^"])
_LOGIC = st.sampled_from(["&&", "||"])
_COMPARE = st.sampled_from(["==", "!=", "<", ">", "<=", ">="])


@st.composite
def _num(draw: st.DrawFn, depth: int = 0, division: bool = True) -> str:
    """An expression that is (mostly) a number; operands of mixed types make errors."""
    if depth >= 4 or draw(st.integers(0, 9)) < 3:
        return draw(_NUM_LEAVES)
    kind = draw(st.integers(0, 9))
    sub = _num(depth + 1, division)
    if kind <= 2:
        op = draw(_ARITH if division else st.sampled_from(["+", "-", "*"]))
        return f"({draw(sub)} {op} {draw(sub)})"
    if kind == 3:
        return f"({draw(sub)} {draw(_BITWISE)} {draw(sub)})"
    if kind == 4:
        return f"({draw(sub)} {draw(_LOGIC)} {draw(sub)})"
    if kind == 5:
        operands = [draw(st.one_of(sub, _str(depth + 1))) for _ in range(draw(st.integers(2, 3)))]
        text = operands[0]
        for operand in operands[1:]:
            text += f" {draw(_COMPARE)} {operand}"
        return f"({text})"
    if kind == 6:
        op = draw(st.sampled_from(["-", "!", "~"]))
        operand = draw(_num(depth + 1, division=False)) if op == "~" else draw(sub)
        return f"({op}{operand})"
    if kind == 7:
        condition = draw(st.one_of(sub, _str(depth + 1)))
        return f"({condition} ? {draw(sub)} : {draw(sub)})"
    if kind == 8:  # a type error now and then
        return f"({draw(sub)} {draw(_ARITH)} {draw(_str(depth + 1))})"
    return draw(_NUM_LEAVES)


@st.composite
def _str(draw: st.DrawFn, depth: int = 0) -> str:
    """An expression that is a string."""
    if depth >= 4 or draw(st.integers(0, 9)) < 4:
        return draw(_STR_LEAVES)
    kind = draw(st.integers(0, 2))
    if kind == 0:
        return f"({draw(_str(depth + 1))} .. {draw(_str(depth + 1))})"
    if kind == 1:
        return f"({draw(_str(depth + 1))} + {draw(_str(depth + 1))})"
    return f"({draw(_num(depth + 1))} ? {draw(_str(depth + 1))} : {draw(_str(depth + 1))})"


@settings(max_examples=1200, deadline=None, derandomize=True)
@given(st.one_of(_num(), _str()))
def test_generated_expressions_agree(expression: str) -> None:
    check(f"{SETUP}r := {expression}")


_FIRST = st.sampled_from(["0", "5", "2.5", "-1.5", "'a'", "'10'", "x", "z", "s", "(1 < 2)"])
_SECOND = st.sampled_from(
    ["0", "1", "2", "2.0", "0.5", "-3", "'b'", "'7'", "'x'", "'true'", "true", "x", "z", "s", "t"]
)
_ASSIGN = st.sampled_from([":=", "=", "+=", "-=", "*=", "/="])


@settings(max_examples=200, deadline=None, derandomize=True)
@given(_FIRST, st.lists(st.tuples(_ASSIGN, _SECOND), min_size=1, max_size=3))
def test_generated_assignments_agree(first: str, steps: list[tuple[str, str]]) -> None:
    """Assignments keep the entry's type; compound operators convert back to it."""
    code = f"{SETUP}r := {first}" + "".join(f"; r {op} {value}" for op, value in steps)
    check(code)


def test_oracle_reads_types_back() -> None:
    assert btcpp("r := 3") == ("value", 3)
    assert btcpp("r := 'x'") == ("value", "x")
    assert btcpp("r := 2.5") == ("value", 2.5)
    assert btcpp("r := nope")[0] == "error"
    assert btcpp("r := 1 +")[0] == "error"
