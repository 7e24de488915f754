"""Fuzzing the scripting language: any text either parses or raises ``ScriptSyntaxError``;
a parsed script either evaluates or raises an aiobt error (``ScriptError``,
``BlackboardError``). Never another exception type, never a hang.

Each target runs ``DEFAULT_EXAMPLES`` fixed examples by default and ``SLOW_EXAMPLES`` fresh
ones in its ``_slow`` twin (``pytest -m slow``).
"""

from __future__ import annotations

import pytest
from hypothesis import event, given

import aiobt
from aiobt.blackboard import EMPTY
from aiobt.script import parse_script

from ._strategies import SCRIPT_ENUMS, grammar_scripts, script_blackboard, token_soup
from ._support import SLOW_TIMEOUT, assert_aiobt_error, fuzz_default, fuzz_slow

_VALUE_TYPES = (int, float, str)


def check_script(source: str) -> None:
    """Parse, then evaluate twice on a fresh blackboard (the second run sees the first
    one's assignments); each step succeeds or raises an aiobt error."""
    try:
        script = parse_script(source)
    except Exception as error:
        assert_aiobt_error(error)
        assert isinstance(error, aiobt.ScriptSyntaxError), type(error)
        event("syntax error")
        return
    bb = script_blackboard()
    for _ in range(2):
        try:
            value = script(bb, SCRIPT_ENUMS)
        except Exception as error:
            assert_aiobt_error(error)
            assert not isinstance(error, aiobt.ScriptSyntaxError), "syntax error at run time"
            event(f"run-time {type(error).__name__}")
            break
        # EMPTY: the value of an entry that exists but was never written (BT.CPP: an empty Any).
        assert value is EMPTY or isinstance(value, _VALUE_TYPES), f"{source!r} returned {value!r}"
    else:
        event("evaluated")
    for key in bb.get_keys():
        entry = bb.get_entry(key)
        assert entry is not None
        assert entry.value is EMPTY or isinstance(entry.value, _VALUE_TYPES), (
            f"{source!r} stored {entry.value!r} in [{key}]"
        )


@fuzz_default
@given(token_soup())
def test_token_soup(source: str) -> None:
    check_script(source)


@fuzz_default
@given(grammar_scripts())
def test_grammar_shaped_scripts(source: str) -> None:
    check_script(source)


@pytest.mark.slow
@pytest.mark.timeout(SLOW_TIMEOUT)
@fuzz_slow
@given(token_soup())
def test_token_soup_slow(source: str) -> None:
    check_script(source)


@pytest.mark.slow
@pytest.mark.timeout(SLOW_TIMEOUT)
@fuzz_slow
@given(grammar_scripts())
def test_grammar_shaped_scripts_slow(source: str) -> None:
    check_script(source)
