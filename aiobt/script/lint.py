"""Load-time checks of scripts beyond their syntax.

A condition (``_skipIf``, ``_while``, ``_failureIf``, ``_successIf``, ``ScriptCondition``'s
``code``, ``Precondition``'s ``if``) whose value is an assignment is refused when the tree is
loaded: ``_skipIf="battery = 3"`` is a typo for ``==`` that BT.CPP accepts, and it overwrites
``battery`` on every evaluation before anything can complain. A deliberate side effect is
still possible: assign in a statement of its own, then test (``n += 1; n > 3``).
"""

from __future__ import annotations

__all__ = ("check_condition",)

from aiobt.errors import ScriptSyntaxError
from aiobt.script.nodes import Assign, Name, Program


def check_condition(program: Program) -> None:
    """Refuse a condition whose value (its last statement) is an assignment.

    Raises:
        ScriptSyntaxError: with the caret under the assignment operator.
    """
    last = program.statements[-1]
    if not isinstance(last, Assign):
        return
    target = last.target
    written = f"the entry [{target.key}]" if isinstance(target, Name) else "its left side"
    on_purpose = 'to assign on purpose, do it in a statement of its own first: "n += 1; n > 3"'
    hint = f"write == to compare; {on_purpose}" if last.op == "=" else on_purpose
    raise ScriptSyntaxError(
        f"a condition must test, not assign: [{last.op}] would overwrite {written} each time "
        f"it is evaluated ({hint})",
        program.source,
        last.pos,
    )
