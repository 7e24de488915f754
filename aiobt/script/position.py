"""Where in a script a run-time error happened, found after the fact from its traceback.

The compiler locates every piece of generated code at the script line and column of the
operator or name it was generated for (see ``compiler._locate``). When a ``ScriptError``
leaves a compiled script, the script's frame in the traceback tells which instruction was
running, and the code object maps that instruction back to the line and column. Nothing is
recorded while the script runs: a script that does not fail pays nothing for this.

Python 3.10 records lines but no columns in its code objects: there, on an error, the script
is compiled once more with script offsets as line numbers, and the failing instruction is
looked up in that copy's line table.
"""

from __future__ import annotations

__all__ = ("error_position", "locate_script_error")

import itertools
import sys
from typing import TYPE_CHECKING

from aiobt.errors import ScriptError, _line_and_column
from aiobt.script.compiler import offset_code
from aiobt.script.nodes import iter_nodes

if TYPE_CHECKING:
    from types import CodeType, TracebackType

    from aiobt.script import CompiledScript


def _script_frame(code: CodeType, traceback: TracebackType | None) -> TracebackType | None:
    while traceback is not None:
        if traceback.tb_frame.f_code is code:
            return traceback
        traceback = traceback.tb_next
    return None


def error_position(script: CompiledScript, exc: BaseException) -> tuple[int, int | None] | None:
    """The 1-based ``(line, column)`` in the script where ``exc`` was raised.

    Args:
        script: the compiled script that was running.
        exc: the exception that left it (its traceback must still be attached).

    Returns:
        The line and column of the operator or name that failed (the column is ``None`` in
        the unlikely case that Python 3.10 compiled the offset variant differently), or
        ``None`` when ``exc`` was not raised inside ``script`` (e.g. the conversion of its
        value to a boolean failed).
    """
    code: CodeType | None = getattr(script, "__code__", None)
    if code is None:
        return None
    frame = _script_frame(code, exc.__traceback__)
    if frame is None:
        return None
    if sys.version_info >= (3, 11):
        # One entry per 2-byte code unit; tb_lasti is the offset of the failing instruction.
        found = next(itertools.islice(code.co_positions(), frame.tb_lasti // 2, None), None)
        if found is not None and found[0] is not None and found[2] is not None:
            return found[0], found[2] + 1
        return frame.tb_lineno, None
    offset = _offset_310(script, code, frame.tb_lasti)
    if offset is None:
        return frame.tb_lineno, None
    return _line_and_column(script.source, offset)


def _offset_310(script: CompiledScript, code: CodeType, lasti: int) -> int | None:
    """Python 3.10: the script offset of the instruction at ``lasti``, from the line table
    of the same code compiled with script offsets as lines (see ``compiler.offset_code``)."""
    variant = offset_code(script.program)
    if variant is None or variant.co_code != code.co_code:
        return None
    for start, end, line in variant.co_lines():
        if start <= lasti < end and line is not None:
            return line - 1
    return None


def _value_position(script: CompiledScript) -> tuple[int, int]:
    """The 1-based line and column where the script's last statement (its value) starts."""
    last = script.program.statements[-1]
    return _line_and_column(script.source, min(node.pos for node in iter_nodes(last)))


def locate_script_error(exc: ScriptError, script: CompiledScript | None, where: str | None) -> None:
    """Give ``exc`` its location: where the script is written and where in it it failed.

    Args:
        exc: the error; an error already located is left as it is.
        script: the script that was running (``None``: the error did not come from a
            script's code, e.g. the text of a ``code`` port could not be read).
        where: ``File "t.xml", line 3, <Open> _skipIf="door"`` (``None`` when unknown).
    """
    if exc.where is not None or exc.line is not None:
        return
    if script is None:
        exc.locate(where, None, None, None)
        return
    found = error_position(script, exc)
    if found is None:  # raised on the script's value, after it ran (e.g. to_bool)
        line, column = _value_position(script)
        exc.locate(where, script.source, line, column)
        return
    exc.locate(where, script.source, *found)
