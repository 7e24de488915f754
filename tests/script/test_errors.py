"""Run-time errors (ScriptError) and the parser and compiler limits (spec §2.5, §2.6, §2.8)."""

from __future__ import annotations

import re
import sys

import pytest

from aiobt.blackboard import Blackboard
from aiobt.errors import ScriptError, ScriptSyntaxError
from aiobt.script import parse_script
from aiobt.script.compiler import INLINE_LIMIT

ENUMS = {"RED": 1}

NOT_ENTRY = "The blackboard entry [r] doesn't exist, yet.\n"
USE_CREATE = "If you want to create a new one, use the operator [:=] instead of [{op}]"

# (code, the message: its start, BT.CPP's words; aiobt may add context after it)
RUNTIME_ERRORS: list[tuple[str, str]] = [
    # names and entries
    ("r:=a1_b", "Variable not found: a1_b"),
    ("x + 1", "Variable not found: x"),
    ("@nope", "Variable not found: @nope"),
    ("r = 5", NOT_ENTRY + USE_CREATE.format(op="=")),
    ("r += 5", NOT_ENTRY + USE_CREATE.format(op="+=")),
    ("r -= 5", NOT_ENTRY + USE_CREATE.format(op="-=")),
    ("r *= 5", NOT_ENTRY + USE_CREATE.format(op="*=")),
    ("r /= 5", NOT_ENTRY + USE_CREATE.format(op="/=")),
    ("'hello' = 'world'", "Assignment left operand not a blackboard entry"),
    ("3.0 = 2.0", "Assignment left operand not a blackboard entry"),
    ("a := 1; a + 1 := 2", "Assignment left operand not a blackboard entry"),
    # empty values
    ("h := h + 1", "The left operand of the operator [+] is not initialized"),
    ("h := 1 + h", "The right operand of the operator [+] is not initialized"),
    ("h := h < 1", "The left operand of the operator [<] is not initialized"),
    ("h := 1 == h", "The right operand of the operator [==] is not initialized"),
    ("h := h && 1", "The left operand of the operator [&&] is not initialized"),
    ("h := h .. 'x'", "The left operand of the operator [..] is not initialized"),
    ("h := -h", "The operand of the operator [-] is not initialized"),
    ("h := !h", "The operand of the operator [!] is not initialized"),
    ("h := h", "The right operand of the operator [:=] is not initialized"),
    ("h := 1; e := e; h = e", "The right operand of the operator [:=] is not initialized"),
    ("h := 1; h += q := q", "The right operand of the operator [:=] is not initialized"),
    ("h := h ? 1 : 2", "Any::cast failed because it is empty"),
    # operand types
    ("'a'+1", "Operation not permitted"),
    ("'a'-'b'", "Operation not permitted"),
    ("'a' * 2", "Operation not permitted"),
    ("'a' && 1", "Operation not permitted"),
    ("1 || 'a'", "Operation not permitted"),
    ("'a'|1", "Operation not permitted"),
    ("!'a'", "Invalid operator for std::string"),
    ("-'a'", "Invalid operator for std::string"),
    ("~'a'", "Invalid operator for std::string"),
    ("1.5|1", "Binary operators are not allowed if one of the operands is not an integer"),
    ("1 & (0/0)", "Binary operators are not allowed if one of the operands is not an integer"),
    ("2 && 1", "Logic operators are not allowed if one of the operands is not castable to bool"),
    (
        "x := 3; 1 || x",
        "Logic operators are not allowed if one of the operands is not castable to bool",
    ),
    ("-1.0 && 1", "Logic operators are not allowed if one of the operands is not castable to bool"),
    ("1 || -0.5", "Logic operators are not allowed if one of the operands is not castable to bool"),
    ("x := 0.5; 1 && -x", "Logic operators are not allowed if one of the operands is not castable"),
    ("~(1e19)", "Number out of range for bitwise operation"),
    (
        "9223372036854775807+1",
        "Loss of precision when converting a large integer number to "
        "floating point:9223372036854775807",
    ),
    ("-9007199254740992", "Loss of precision"),
    ("9007199254740992 == 1", "Loss of precision"),
    ("9007199254740992 | 1", "Loss of precision"),
    # strings as numbers
    ("'abc'==1", "Any failed string to number conversion: 'abc'"),
    ("' 1'==1", "Any failed string to number conversion: ' 1'"),
    ("'x' ? 1 : 2", "Any failed string to number conversion: 'x'"),
    ("'' ? 1 : 2", "Any failed string to number conversion: ''"),
    ("'true' ? 1 : 2", "Any failed string to number conversion: 'true'"),
    # assignments keep the entry's type
    ("r:=5; r='x'", "Any failed string to number conversion: 'x'"),
    ("r:=5; r:='x'", "Any failed string to number conversion: 'x'"),
    (
        "r:=5; r=2.5",
        "Error assigning a value to entry [r] with type [int]. \n"
        "The right operand has type [float] and can't be converted to [int]",
    ),
    ("r:=5; r:=1e19", "Error assigning a value to entry [r] with type [int]. \n"),
    (
        "r:='s'; r=5",
        "Error assigning a value to entry [r] with type [str]. \n"
        "The right operand has type [int] and can't be converted to [str]",
    ),
    ("r:='s'; r:=5", "Error assigning a value to entry [r] with type [str]."),
    ("r:=5; r/=2", "Invalid floating point to integer conversion"),
    ("r:=1; r+=0.5", "Invalid floating point to integer conversion"),
    ("r:=5; r+='1'", "Any::copyInto fails"),
    ("r:='a'; r+=1", "This Assignment operator can't be used with a non-numeric type"),
    ("r:='a'; r-='b'", "Operator not supported for strings"),
    ("r:='a'; r*='b'", "Operator not supported for strings"),
    ("r:=1; r+=r2", "Variable not found: r2"),
]


def _message(code: str, padded: bool = False) -> str:
    if padded:
        code = "_pad := 0;" + "_pad;" * (INLINE_LIMIT // 2 + 1) + code
    bb = Blackboard.create()
    script = parse_script(code)
    with pytest.raises(ScriptError) as info:
        script(bb, ENUMS)
    return str(info.value)


@pytest.mark.parametrize(("code", "message"), RUNTIME_ERRORS)
def test_runtime_error(code: str, message: str) -> None:
    assert _message(code).startswith(message)


@pytest.mark.parametrize(("code", "message"), RUNTIME_ERRORS)
def test_runtime_error_without_inline_fast_paths(code: str, message: str) -> None:
    assert _message(code, padded=True).startswith(message)


def test_operation_not_permitted_names_operator_and_types() -> None:
    assert _message("'a' - 1") == "Operation not permitted: [str] - [int]"


def test_mixing_other_types_in_comparisons() -> None:
    bb = Blackboard.create()
    bb.set("obj", [1])
    with pytest.raises(ScriptError) as info:
        parse_script("obj < 1")(bb)
    assert str(info.value).startswith(
        "Can't mix different types in Comparison. Left operand [list] right operand [int]"
    )


def test_ternary_on_other_types() -> None:
    bb = Blackboard.create()
    bb.set("obj", [1])
    with pytest.raises(
        ScriptError, match=r"no known safe conversion between \[list\] and \[float\]"
    ):
        parse_script("obj ? 1 : 2")(bb)


def test_a_script_error_is_not_a_syntax_error() -> None:
    script = parse_script("a + 1")  # unknown names are found when the script runs
    with pytest.raises(ScriptError) as info:
        script(Blackboard.create())
    assert type(info.value) is ScriptError


class TestSyntaxErrorMessages:
    @pytest.mark.parametrize(
        ("code", "text"),
        [
            ("r := 3 % 2", "Invalid token '%' (at line 1, column 8)\n    r := 3 % 2\n           ^"),
            ("  ", "Empty Script (at line 1, column 1)\n      \n    ^"),
            (
                "a := (1;",
                "expected ')' (got ';') (at line 1, column 8)\n    a := (1;\n           ^",
            ),
            (";", "Expected operand (got ';') (at line 1, column 1)\n    ;\n    ^"),
        ],
    )
    def test_syntax_error_text(self, code: str, text: str) -> None:
        with pytest.raises(ScriptSyntaxError) as info:
            parse_script(code)
        assert str(info.value) == text

    def test_long_line_is_cut_around_the_error(self) -> None:
        code = "a := 1 + " * 50 + "%" + " + 1" * 50
        with pytest.raises(ScriptSyntaxError) as info:
            parse_script(code)
        text = str(info.value)
        shown, caret = text.split("\n")[1:]
        assert len(shown) <= 210
        assert "%" in shown
        # errors.py puts the caret one column late on cut lines (reported, not ours to fix)
        assert "%" in shown[caret.index("^") - 1 : caret.index("^") + 1]


class TestLimits:
    """Huge or deep scripts run or fail with ScriptSyntaxError; never RecursionError."""

    @pytest.mark.parametrize(
        ("code", "expected"),
        [
            ("+".join(["1"] * 30_000), 30_000.0),
            ("a := 2; " + "*".join(["a"] * 30_000) + " == 0", 0.0),
            ("-".join(["1"] * 30_000), 1.0 - 29_999),
            ("<".join(["1"] * 20_000), 0.0),
            ("&&".join(["1"] * 20_000), 1.0),
            ("..".join(["'x'"] * 20_000), "x" * 20_000),
            ("a := 0; " + "a := a + 1; " * 9_000 + "a", 9_000),
            ("'" + "y" * 100_000 + "'", "y" * 100_000),
        ],
    )
    def test_long_scripts_run(self, code: str, expected: object) -> None:
        assert parse_script(code)(Blackboard.create()) == expected

    def test_a_100_kb_script_runs(self) -> None:
        code = "n := 0; " + "n := n + 1 > 0 ? n + 1 : n; " * 3_600
        assert len(code) > 100_000
        assert parse_script(code)(Blackboard.create()) == 3_600

    @pytest.mark.parametrize(
        "code",
        [
            "(" * 10_000 + "1" + ")" * 10_000,
            "-" * 10_000 + "1",
            "x := " * 10_000 + "1",
            "0 ? 1 : " * 10_000 + "2",
            "(1 < " * 300 + "2" + ")" * 300,
        ],
    )
    def test_deep_scripts_fail_cleanly(self, code: str) -> None:
        with pytest.raises(ScriptSyntaxError, match=r"too deeply nested"):
            parse_script(code)

    def test_deepest_allowed_nesting_compiles_and_runs_on_a_busy_stack(self) -> None:
        code = "1 ? " * 60 + "(" * 60 + "x := 7" + ")" * 60 + " : 0" * 60
        depth = 0

        def dive() -> object:
            nonlocal depth
            depth += 1
            if depth < sys.getrecursionlimit() // 3:
                return dive()
            return parse_script(code)(Blackboard.create())

        assert dive() == 7

    def test_nested_comparison_chains_compile(self) -> None:
        code = "(" * 150 + "1 < 2" + " < 3)" * 150
        assert parse_script(code)(Blackboard.create()) == 1.0


def test_error_message_mentions_no_python_internals() -> None:
    for code, _ in RUNTIME_ERRORS:
        message = _message(code)
        assert not re.search(r"Traceback|_aiobt|_v\d|NoneType", message), message
