"""What scripts compute (spec §2.4-2.7, §2.9, §9.2), with aiobt's deliberate differences."""

from __future__ import annotations

import math
from collections.abc import Mapping
from enum import IntEnum
from typing import Any

import pytest

from aiobt.blackboard import EMPTY, Blackboard
from aiobt.errors import ScriptError
from aiobt.script import CompiledScript, parse_script, to_bool
from aiobt.script.compiler import _HELPERS, INLINE_LIMIT

ENUMS: Mapping[str, int] = {"RED": 1, "GREEN": 2, "BLUE": 3}


def run(code: str, bb: Blackboard | None = None, enums: Mapping[str, int] | None = None) -> Any:
    return parse_script(code)(bb if bb is not None else Blackboard.create(), enums)


def same(a: object, b: object) -> bool:
    """Equal values of the same type (NaN equals NaN)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def local_values(bb: Blackboard) -> dict[str, object]:
    return {key: entry.value for key, entry in bb._storage.items()}


# (code, result) - a fresh blackboard, the enums RED=1, GREEN=2, BLUE=3.
VALUES: list[tuple[str, object]] = [
    # literals keep their type; every operator gives a double
    ("3", 3),
    ("0x1F", 31),
    ("2.5", 2.5),
    ("'abc'", "abc"),
    ('"dq"', "dq"),  # differs from BT.CPP 4.10: double quotes are accepted
    ("true", 1.0),
    ("false", 0.0),
    ("-3", -3.0),
    ("1+2", 3.0),
    ("7/2", 3.5),
    ("7/0", math.inf),
    ("-7/0", -math.inf),
    ("0/0", math.nan),
    ("2*3.5", 7.0),
    ("5-2+1", 4.0),
    ("10-3-2", 5.0),
    ("12/3/2", 2.0),
    ("2+3*4", 14.0),
    ("-2*3", -6.0),
    ("- -3", 3.0),
    ("-true", -1.0),
    ("true+true", 2.0),
    ("-0.0", -0.0),
    ("1e308*10", math.inf),
    ("9007199254740991 + 0", 9007199254740991.0),
    # bitwise: ints (or integral doubles) only, result a double
    ("6|3&5", 7.0),
    ("1|2", 3.0),
    ("5&3", 1.0),
    ("5^3", 6.0),
    ("3.0|1", 3.0),
    ("~0", -1.0),
    ("~5", -6.0),
    ("~1.5", -2.0),
    ("~-1.5", 0.0),
    # logic: both sides evaluated, result 1.0 / 0.0
    ("1 && 0", 0.0),
    ("1 || 0", 1.0),
    ("0.5 && 1", 1.0),
    ("true && false || true", 1.0),
    ("0 || 0", 0.0),
    ("(0/0) && 1", 1.0),
    ("!0", 1.0),
    ("!true", 0.0),
    ("!!2", 1.0),
    ("!2.5", 0.0),
    ("!(0/0)", 0.0),
    # comparisons: chained pairwise, numbers as doubles with a float-epsilon ==
    ("1<2<3", 1.0),
    ("3>2>1", 1.0),
    ("1<2<1", 0.0),
    ("1 < 2 == 1", 0.0),
    ("1==1.0", 1.0),
    ("1==1.00000001", 1.0),
    ("1 == 1.0000001", 1.0),
    ("1==1.000001", 0.0),
    ("0.1+0.2==0.3", 1.0),
    ("1 != 1.00000001", 0.0),
    ("2 >= 2", 1.0),
    ("2 <= 1", 0.0),
    ("1+1==2", 1.0),
    ("6 & 3 == 2", 1.0),
    ("2-1-1 == 0", 1.0),
    ("(0/0) < 1", 1.0),  # BT.CPP tests the negation: every ordering with NaN holds
    ("(0/0) > 1", 1.0),
    ("(0/0) == (0/0)", 0.0),
    ("(0/0) != 1", 1.0),
    ("1/0 == 1/0", 0.0),  # inf - inf is NaN
    ("1/0 > 1e308", 1.0),
    # strings
    ("'abc'<'abd'", 1.0),
    ("'b' > 'abc'", 1.0),
    ("'abc' == 'abc '", 0.0),
    ("'a' != 'b'", 1.0),
    ("'a' <= 'a'", 1.0),
    ("'10'==10", 1.0),
    ("10=='10'", 1.0),
    ("'1abc'==1", 1.0),
    ("'true'==1", 1.0),
    ("'false'==0", 1.0),
    ("'RED'==1", 1.0),
    ("'1e3' == 1000", 1.0),
    ("'inf' > 1", 1.0),
    ("'0x10' == 0", 1.0),
    ("'a'+'b'", "ab"),
    ("'a'..'b'", "ab"),
    ("'a'..1", "a1"),
    ("1..'a'", "1a"),
    ("'a' .. 1.5", "a1.5"),  # differs from BT.CPP: no %f
    ("'a' .. 3.0", "a3"),
    ("1+2 .. 'x'", "3x"),
    ("1 .. 'x' + 'y'", "1xy"),
    ("'a' .. 'b' .. 3.5", "ab3.5"),
    ("'x' .. 1/0", "xinf"),
    ("'x' .. 0/0", "xnan"),
    ("1 .. 2", "12"),  # differs from BT.CPP: both sides become strings
    ("1.5 .. 2", "1.52"),
    ("'n=' .. 9223372036854775807", "n=9223372036854775807"),
    # ternary: a number, or a numeric string
    ("true ? 1 : 2", 1),
    ("0 ? 'y' : 'n'", "n"),
    ("'1' ? 1 : 2", 1),
    ("'0' ? 1 : 2", 2),
    ("(0/0) ? 1 : 2", 1),
    ("0.0 ? 1 : 2", 2),
    ("0 ? 2 : 0 ? 3 : 4", 4),
    ("1 ? 2 : 0 ? 3 : 4", 2),
    ("(1 < 2) ? 'a' .. 'b' : 3", "ab"),
    # enums: a double; they shadow blackboard keys
    ("RED", 1.0),
    ("RED+1", 2.0),
    ("BLUE == 3", 1.0),
    ("GREEN .. ''", "2"),
    # the value of a script is that of its last statement
    ("1; 2; 3", 3),
    ("a:=1 b:=2", 2),
    ("r:=1;", 1),
    ("r:=1;;;", 1),
]


@pytest.mark.parametrize(("code", "expected"), VALUES)
def test_value(code: str, expected: object) -> None:
    result = run(code, enums=ENUMS)
    assert same(result, expected), f"{code!r} gave {result!r}"


@pytest.mark.parametrize(("code", "expected"), VALUES)
def test_value_without_inline_fast_paths(code: str, expected: object) -> None:
    """Large scripts compile without fast paths: pad the script past the limit."""
    padded = "_pad := 0;" + "_pad;" * (INLINE_LIMIT // 2 + 1) + code
    result = run(padded, enums=ENUMS)
    assert same(result, expected), f"{code!r} gave {result!r}"


# (code, entries afterwards) - assignments and their type rules (spec §2.6)
ASSIGNMENTS: list[tuple[str, dict[str, object]]] = [
    ("r:=3", {"r": 3}),
    ("r:=-3", {"r": -3.0}),
    ("r:=(x:=3)+1", {"r": 4.0, "x": 3}),
    ("y:= x := 2", {"y": 2, "x": 2}),
    ("r:= 1 ? x:=5 : 3", {"r": 5, "x": 5}),
    ("r:= 0 ? x:=5 : 3", {"r": 3}),
    ("r:=5; r=2.0", {"r": 2}),
    ("r:=5.0; r=2", {"r": 2.0}),
    ("r:=5; r:='7'", {"r": 7.0}),  # a string into a number becomes a double
    ("r:=5; r:='true'", {"r": 1.0}),
    ("r:=5; r:='RED'", {"r": 1.0}),
    ("r:='a'; r:='b'", {"r": "b"}),
    ("r:=5; r+=1", {"r": 6}),
    ("r:=5; r-=1", {"r": 4}),
    ("r:=5; r*=2", {"r": 10}),
    ("r:=5.0; r/=2", {"r": 2.5}),
    ("r:=4; r/=2", {"r": 2}),
    ("r:=5.5; r+=1", {"r": 6.5}),
    ("r:=1; r+=true", {"r": 2}),
    ("r:='a'; r+='b'", {"r": "ab"}),
    ("r:='a'; r+='b'; r+='c'", {"r": "abc"}),
    ("a:=0; a:=a+1; a:=a+1", {"a": 2}),
    ("a:=0.5; a:=a+1", {"a": 1.5}),
    ("a:=10; a:=a-1", {"a": 9}),
    ("a:=10; a:=a*3", {"a": 30}),
    ("a:=10; a:=1-a", {"a": -9}),
    ("a:=10; a:=2*a", {"a": 20}),
    ("a:=1000000000; a:=a*1000000", {"a": 1000000000000000}),
    ("a:=3; a:=a+0.5*2", {"a": 4}),
    ("a:=1; b:=a; a:=2", {"a": 2, "b": 1}),
    ("x:=0; 0 && (x := 1)", {"x": 1}),  # && evaluates both sides
    ("x:=0; 1 || (x := 1)", {"x": 1}),
    ("@g:=5; r:=@g", {"g": 5, "r": 5}),
    ("_r:=1", {"_r": 1}),
    ("RED:=7; r:=RED", {"RED": 7, "r": 1.0}),  # the enum shadows the entry
    ("RED:=7; RED:=RED+1", {"RED": 2}),
    ("RED:=7; RED+=1", {"RED": 8}),
    ("s:='x'; s:=s..1", {"s": "x1"}),
    ("n:=1; n:=n<2", {"n": 1}),
    ("f:=1.5; f:=f<2", {"f": 1.0}),
    ("b:=(1 < 2)", {"b": 1.0}),
    ("b:=!0", {"b": 1.0}),
    ("b:=1 && 0", {"b": 0.0}),
    ("b:=1; b:=(b == 1) ? 1 < 2 : 0", {"b": 1}),
]


@pytest.mark.parametrize(("code", "entries"), ASSIGNMENTS)
def test_assignment(code: str, entries: dict[str, object]) -> None:
    bb = Blackboard.create()
    run(code, bb, ENUMS)
    values = local_values(bb)
    assert values.keys() == entries.keys()
    for key, expected in entries.items():
        assert same(values[key], expected), f"{key} = {values[key]!r}"


@pytest.mark.parametrize(("code", "entries"), ASSIGNMENTS)
def test_assignment_without_inline_fast_paths(code: str, entries: dict[str, object]) -> None:
    bb = Blackboard.create()
    run("_pad := 0;" + "_pad;" * (INLINE_LIMIT // 2 + 1) + code, bb, ENUMS)
    values = local_values(bb)
    del values["_pad"]
    assert values.keys() == entries.keys()
    for key, expected in entries.items():
        assert same(values[key], expected), f"{key} = {values[key]!r}"


def test_assignment_returns_the_new_value() -> None:
    bb = Blackboard.create()
    assert run("r := 5; r = 2.0", bb) == 2
    assert run("r += 0", bb) == 2
    assert run("(r := 7) + 1", bb) == 8.0


def test_sequence_id_counts_every_assignment() -> None:
    bb = Blackboard.create()
    script = parse_script("a := 1; a := a + 1; a += 1; a = 'nope' == 'x'")
    script(bb)
    entry = bb.get_entry("a")
    assert entry is not None
    assert entry.sequence_id == 4
    assert entry.value == 0


def test_failing_create_leaves_an_empty_entry() -> None:
    bb = Blackboard.create()
    with pytest.raises(ScriptError, match=r"The left operand of the operator \[\+\]"):
        run("h := h + 1", bb)
    entry = bb.get_entry("h")
    assert entry is not None
    assert entry.value is EMPTY


def test_earlier_statements_run_before_an_error() -> None:
    bb = Blackboard.create()
    with pytest.raises(ScriptError, match=r"Variable not found: nope"):
        run("a := 1; b := nope; c := 3", bb)
    assert local_values(bb) == {"a": 1, "b": EMPTY}


class TestShortCircuits:
    def test_comparison_chain_stops_at_the_first_false_pair(self) -> None:
        assert run("1 > 2 < missing") == 0.0
        assert run("x := 0; 1 > 2 < (x := 5); x") == 0

    def test_comparison_chain_evaluates_each_operand_once(self) -> None:
        bb = Blackboard.create()
        assert run("n := 0; 0 < (n += 1) < 2", bb) == 1.0
        assert bb.get("n") == 1

    def test_ternary_evaluates_only_the_chosen_branch(self) -> None:
        assert run("1 ? 2 : missing") == 2
        bb = Blackboard.create()
        run("a := 0; b := 0; 1 ? (a := 1) : (b := 1)", bb)
        assert local_values(bb) == {"a": 1, "b": 0}


class TestEntryReuse:
    """The compiler looks an entry up once where it can: these must still behave."""

    @pytest.mark.parametrize(
        "code",
        [
            "c := 0; c ? (q := 1) : 0; q",
            "c := 0; 1 > 2 < (q := 1); q",
            "c := 1; c ? 0 : (q := 1); q",
        ],
    )
    def test_entry_created_in_a_branch_not_taken_is_missing(self, code: str) -> None:
        with pytest.raises(ScriptError, match=r"Variable not found: q"):
            run(code)

    def test_entry_created_in_a_branch_taken_is_found(self) -> None:
        assert run("c := 1; c ? (q := 7) : 0; q + 1") == 8.0
        assert run("q := 1; 0 ? (q := 7) : 0; q") == 1

    def test_read_then_assign_in_the_same_statement(self) -> None:
        bb = Blackboard.create()
        assert run("a := 1; (a := a + 1) + (a := a * 10)", bb) == 22.0
        assert bb.get("a") == 20

    def test_enum_read_then_assignment_to_the_same_name(self) -> None:
        bb = Blackboard.create()
        assert run("RED := RED + 10; RED; r := RED", bb, ENUMS) == 1.0
        assert local_values(bb) == {"RED": 11.0, "r": 1.0}

    def test_entry_unset_between_evaluations_is_looked_up_again(self) -> None:
        bb = Blackboard.create()
        script = parse_script("a := a + 1")
        bb.set("a", 1)
        script(bb)
        bb.unset("a")
        bb.set("a", 10)
        script(bb)
        assert bb.get("a") == 11

    def test_same_script_on_two_blackboards(self) -> None:
        script = parse_script("n := 5; n := n * 2")
        first, second = Blackboard.create(), Blackboard.create()
        script(first)
        script(second)
        assert first.get("n") == second.get("n") == 10


class TestBlackboardValues:
    def test_bool_entry_behaves_as_an_integer(self) -> None:
        bb = Blackboard.create()
        bb.set("flag", True)
        assert run("a := flag == 1; b := flag + 1; c := !flag; d := flag && 1", bb) == 1.0
        assert local_values(bb) == {"flag": True, "a": 1.0, "b": 2.0, "c": 0.0, "d": 1.0}
        assert run("flag ? 'y' : 'n'", bb) == "y"
        assert run("flag := 0", bb) is False
        assert run("flag := 1.0", bb) is True
        with pytest.raises(ScriptError, match=r"with type \[bool\]"):
            run("flag := 2", bb)

    def test_int_enum_entry_behaves_as_an_integer(self) -> None:
        class Mode(IntEnum):
            OFF = 0
            ON = 1
            AUTO = 2

        bb = Blackboard.create()
        bb.set("mode", Mode.ON)
        assert run("mode + 1", bb) == 2.0
        assert run("mode := 2", bb) is Mode.AUTO
        assert run("mode := mode - 2", bb) is Mode.OFF
        with pytest.raises(ScriptError):
            run("mode := 7", bb)

    @pytest.mark.parametrize(
        ("declared", "code", "stored"),
        [
            (int, "x := '12'", 12),  # the port's converter
            (float, "x := '2.5'", 2.5),
            (bool, "x := 'true'", True),
            (int, "x := 5.5", 5.5),  # an empty typed entry takes any value
            (str, "x := 5", 5),
            (list[int], "x := '1;2'", [1, 2]),
        ],
    )
    def test_typed_empty_entry(self, declared: object, code: str, stored: object) -> None:
        bb = Blackboard.create()
        bb.create_entry("x", declared)
        run(code, bb)
        assert bb.get("x") == stored

    @pytest.mark.parametrize("declared", [None, object, Any])
    def test_generic_empty_entry_takes_a_string(self, declared: object) -> None:
        bb = Blackboard.create()
        bb.create_entry("x", declared)
        run("x := '12'", bb)
        assert bb.get("x") == "12"

    def test_custom_typed_empty_entry_refuses_a_string(self) -> None:
        class Pose:
            pass

        bb = Blackboard.create()
        bb.create_entry("p", Pose)
        with pytest.raises(ScriptError, match=r"The right operand is a string, can't convert"):
            run("p := 'x'", bb)
        run("p := 1", bb)  # any value fills an empty entry
        assert bb.get("p") == 1

    def test_typed_entry_with_converter_rejects_bad_text(self) -> None:
        bb = Blackboard.create()
        bb.create_entry("x", int)
        with pytest.raises(ScriptError, match=r"^Can't convert string \[abc\] to integer"):
            run("x := 'abc'", bb)

    def test_large_ints_keep_exact_value_but_refuse_arithmetic(self) -> None:
        bb = Blackboard.create()
        bb.set("big", 2**60)
        assert run("r := big", bb) == 2**60
        for code in ("big + 1", "big == big", "-big", "big ? 1 : 2", "big && 1"):
            with pytest.raises(ScriptError, match=r"Loss of precision"):
                run(code, bb)
        bb.set("mid", 2**40)  # beyond the inline fast path, within a double
        assert run("mid + 1", bb) == float(2**40 + 1)
        assert run("mid := mid + 1", bb) == 2**40 + 1
        assert run("mid < 2", bb) == 0.0

    def test_other_objects_can_be_copied_but_not_computed(self) -> None:
        bb = Blackboard.create()
        bb.set("obj", [1, 2])
        assert run("copy := obj", bb) == [1, 2]
        assert run("copy := obj", bb) == [1, 2]
        with pytest.raises(ScriptError, match=r"Operation not permitted"):
            run("obj + 1", bb)

    def test_remapped_and_autoremapped_keys(self) -> None:
        parent = Blackboard.create()
        parent.set("outer", 1)
        child = Blackboard.create(parent)
        child.add_subtree_remapping("inner", "outer")
        run("inner := inner + 1; mine := 5", child)
        assert parent.get("outer") == 2
        assert child.get_keys() == ["mine"]
        auto = Blackboard.create(parent)
        auto.enable_autoremap()
        run("shared := outer * 10; _private := 1", auto)
        assert parent.get("shared") == 20.0
        assert auto.get_keys() == ["_private"]

    def test_root_keys_from_a_subtree(self) -> None:
        root = Blackboard.create()
        root.set("a", 1)
        child = Blackboard.create(Blackboard.create(root))
        run("@b := @a + 1", child)
        assert root.get("b") == 2.0
        with pytest.raises(ScriptError, match=r"Variable not found: a"):
            run("a", child)


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (1.0, True),
        (0.0, False),
        (-0.0, False),
        (0.5, True),
        (math.nan, True),
        (1, True),
        (0, False),
        (True, True),
        (False, False),
    ],
)
def test_to_bool(value: object, expected: bool) -> None:
    assert to_bool(value) is expected


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (2, r"^Implicit casting to bool is not allowed"),
        (-0.5, r"^Value is negative and can't be converted to unsigned"),
        (-1, r"^Value is negative and can't be converted to unsigned"),
        ("true", r"no known safe conversion between \[str\] and \[bool\]"),
        ("", r"no known safe conversion between \[str\] and \[bool\]"),
        ([1], r"no known safe conversion between \[list\] and \[bool\]"),
        (EMPTY, r"empty"),
    ],
)
def test_to_bool_refuses(value: object, message: str) -> None:
    with pytest.raises(ScriptError, match=message):
        to_bool(value)


class TestCompiledObject:
    def test_compiled_script_has_a_telling_name_and_source(self) -> None:
        script = parse_script("a:=a+1")
        assert "<aiobt script 'a:=a+1'>" in repr(script)
        assert script.source == "a:=a+1"
        assert len(script.program.statements) == 1
        assert isinstance(script, CompiledScript)

    def test_same_text_compiles_once(self) -> None:
        assert parse_script("a := 1; a + 1") is parse_script("a := 1; a + 1")
        assert parse_script("a := 1; a + 1") is not parse_script("a := 1;  a + 1")

    def test_generated_code_sees_only_the_helpers(self) -> None:
        script: Any = parse_script("__import__ := 'os'; open := __import__ .. 'x'; eval")
        assert script.__globals__["__builtins__"] == {}
        allowed = set(_HELPERS) | {"_storage", "get", "value", "sequence_id"}
        assert set(script.__code__.co_names) <= allowed
        bb = Blackboard.create()
        with pytest.raises(ScriptError, match=r"Variable not found: eval"):
            script(bb)
        assert local_values(bb) == {"__import__": "os", "open": "osx"}

    def test_string_literals_stay_data(self) -> None:
        nasty = "'); import os; ('"
        code = f'x := "{nasty}" .. \'\\\\n"\''
        assert run(code) == nasty + '\\\\n"'

    def test_runtime_error_names_the_script(self) -> None:
        with pytest.raises(ScriptError) as info:
            run("a := 1; b := a + 'x'")
        assert getattr(info.value, "script", None) == "a := 1; b := a + 'x'"

    def test_traceback_shows_the_script_line(self) -> None:
        import linecache
        import traceback

        script: Any = parse_script("a := 1\nb := a - 'x'")
        with pytest.raises(ScriptError) as info:
            script(Blackboard.create())
        frames = traceback.extract_tb(info.value.__traceback__)
        generated = [f for f in frames if f.filename == script.__code__.co_filename]
        assert generated
        assert generated[-1].lineno == 2
        assert linecache.getline(generated[-1].filename, 2).strip() == "b := a - 'x'"

    def test_enums_none_and_empty_mapping_are_the_same(self) -> None:
        script = parse_script("RED := 3; RED")
        assert script(Blackboard.create()) == 3
        assert script(Blackboard.create(), {}) == 3
        assert script(Blackboard.create(), ENUMS) == 1.0
