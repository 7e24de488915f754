"""The BT.CPP 4 scripting language: parse once, evaluate against a blackboard on every tick.

    >>> from aiobt import Blackboard
    >>> script = parse_script("a := 1; a += 2; a * 2")
    >>> bb = Blackboard.create()
    >>> script(bb)
    6.0
    >>> bb.get("a")
    3

Stages, one module each: ``lexer`` (text -> tokens), ``parser`` (tokens -> ``nodes``),
``compiler`` (nodes -> a Python function through the ``ast`` module), ``runtime`` (the
operator semantics the compiled code calls).
"""

from __future__ import annotations

__all__ = ("CompiledScript", "parse_script", "to_bool", "validate_script")

import functools
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Protocol, cast, runtime_checkable

from aiobt.script.compiler import compile_program
from aiobt.script.nodes import Program
from aiobt.script.parser import parse_program
from aiobt.script.runtime import to_bool

if TYPE_CHECKING:
    from aiobt.blackboard import Blackboard


@runtime_checkable
class CompiledScript(Protocol):
    """A parsed and compiled script: call it with a blackboard (and the scripting enums).

    ``script(bb, enums)`` evaluates every statement in order and returns the value of the
    last one. It raises ``ScriptError`` for run-time errors, annotated with the script text
    (attribute ``script``). The object is the generated Python function itself, so a call
    costs no more than a function call.
    """

    #: The script text.
    source: str
    #: The parse tree.
    program: Program

    def __call__(self, bb: Blackboard, enums: Mapping[str, int] | None = None, /) -> Any: ...


def parse_script(code: str) -> CompiledScript:
    """Parse and compile ``code`` once.

    The compiled script keeps no state between calls, so the same text gives the same object
    (a tree with a thousand ``_skipIf="false"`` compiles it once).

    Raises:
        ScriptSyntaxError: the script does not parse ("Empty Script", "Invalid token '%'",
            "expected ')' (got ';')", ...), with the column and a caret line.
    """
    return _compiled(code)


@functools.lru_cache(maxsize=1024)
def _compiled(code: str) -> CompiledScript:
    program = parse_program(code)
    function: Any = compile_program(program)
    function.source = code
    function.program = program
    return cast(CompiledScript, function)


def validate_script(code: str) -> None:
    """Check that ``code`` parses, without compiling it.

    Raises:
        ScriptSyntaxError: as :func:`parse_script`.
    """
    parse_program(code)
