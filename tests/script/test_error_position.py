"""Where a run-time error happened in a script: the operator or name, from the traceback.

The same position whatever code path ran: the inline fast paths or the helpers only
(scripts above ``INLINE_LIMIT`` nodes), with or without scripting enums; and on every Python
version (3.10 has no columns in its code objects: see ``aiobt.script.position``).
"""

from __future__ import annotations

import pytest

from aiobt.blackboard import Blackboard
from aiobt.errors import ScriptError
from aiobt.script import parse_script
from aiobt.script.compiler import INLINE_LIMIT
from aiobt.script.position import error_position, locate_script_error
from tests.script.test_errors import ENUMS, RUNTIME_ERRORS

#: (code, the text from the caret on)
PINNED = [
    ("r:=a1_b", "a1_b"),
    ("r = 5", "= 5"),
    ("'hello' = 'world'", "= 'world'"),
    ("h := h + 1", "+ 1"),
    ("h := -h", "-h"),
    ("h := h ? 1 : 2", "? 1 : 2"),
    ("1 & (0/0)", "& (0/0)"),
    ("x := 0.5; 1 && -x", "&& -x"),
    ("9223372036854775807+1", "+1"),
    ("r:=5; r:=1e19", ":=1e19"),
    ("r:='a'; r+=1", "+=1"),
    ("r:=1; r+=r2", "r2"),
    ("a := 1; b := (a + 2) * (a .. 'x')", "* (a .. 'x')"),
    ("a := 1; b := a > 0 ? c : 2", "c : 2"),
    ("a := 1; a < 2 < 'x'", "< 2 < 'x'"),
]


def _caret_text(code: str, enums: dict[str, int] | None = None) -> str:
    script = parse_script(code)
    with pytest.raises(ScriptError) as info:
        script(Blackboard.create(), enums)
    found = error_position(script, info.value)
    assert found is not None
    line, column = found
    assert column is not None
    return code.split("\n")[line - 1][column - 1 :]


@pytest.mark.parametrize(("code", "expected"), PINNED)
def test_pinned_positions(code: str, expected: str) -> None:
    assert _caret_text(code) == expected


@pytest.mark.parametrize(("code", "message"), RUNTIME_ERRORS)
def test_every_error_has_the_same_position_on_every_path(code: str, message: str) -> None:
    plain = _caret_text(code)
    assert _caret_text(code, ENUMS) == plain
    padded = "_pad := 0;" + "_pad;" * (INLINE_LIMIT // 2 + 1) + code
    assert _caret_text(padded) == plain


def test_second_line() -> None:
    assert _caret_text("a := 1\nb := a - 'x'") == "- 'x'"


def test_an_error_not_raised_by_the_script_has_no_position() -> None:
    script = parse_script("a := 2; a")
    assert error_position(script, ScriptError("raised elsewhere")) is None


def test_locating_twice_keeps_the_first_location() -> None:
    script = parse_script("x")
    with pytest.raises(ScriptError) as info:
        script(Blackboard.create())
    locate_script_error(info.value, script, "first")
    locate_script_error(info.value, script, "second")
    assert info.value.where == "first"
    assert str(info.value) == "first: Variable not found: x (at line 1, column 1)\n    x\n    ^"


def test_long_lines_are_cut_around_the_caret() -> None:
    code = "a := 1; " + "a := a + 1; " * 30 + "b := a .. c"
    script = parse_script(code)
    with pytest.raises(ScriptError) as info:
        script(Blackboard.create())
    locate_script_error(info.value, script, None)
    _, shown, caret = str(info.value).split("\n")
    assert len(shown) <= 4 + 200
    assert shown[caret.index("^") :] == "c"
