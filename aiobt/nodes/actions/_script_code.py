"""The ``code`` port shared by Script and ScriptCondition: read, parse once, re-parse on change.

BT.CPP keeps this logic twice, as ``loadExecutor()`` in actions/script_node.h and
actions/script_condition.h; aiobt keeps it once, here.
"""

from __future__ import annotations

__all__ = ("CODE", "ScriptCode", "code_as_text")

from typing import Final

from ...blackboard import EMPTY
from ...convert import number_to_string
from ...errors import BlackboardError, LogicError, ScriptError, ScriptSyntaxError
from ...ports import blackboard_key
from ...script import CompiledScript, parse_script
from ...script.lint import check_condition
from ..tree_node import TreeNode

#: The port name, verbatim from BT.CPP.
CODE: Final = "code"


def code_as_text(value: object) -> str:
    """A ``code`` value read from the blackboard, as the text of a script.

    BT.CPP reads the port as ``std::string``: numbers turn into their decimal text.
    """
    if isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return number_to_string(value)
    return str(value)


class ScriptCode:
    """The script of one node's ``code`` port.

    A literal ``code`` is parsed once, when the node is created. ``code="{key}"`` reads the
    text from the blackboard: when the node is created (the entry must exist and hold text)
    and again on every tick, re-parsing only when the text changed.

    It holds no reference to its node (the node holds it: a cycle would keep a dropped
    tree for the garbage collector); the node passes itself to ``current()``.

    Args:
        node: the node that owns the port.
        owner: the node kind named in errors (``"Script"``, ``"ScriptCondition"``).
        allow_empty: whether ``code=""`` is accepted (as a script that does nothing).
        condition: the code is a test (ScriptCondition): its value must not be an
            assignment (see ``aiobt.script.lint``).

    Raises:
        LogicError: the port has no value, or refers to an entry that is missing or empty
            ("Missing port [code] in Script"); ``code=""`` when ``allow_empty`` is false.
        ScriptSyntaxError: the code does not parse (all-blank code is "Empty Script").
    """

    __slots__ = (
        "_allow_empty",
        "_condition",
        "_key",
        "_owner",
        "_text",
        "dynamic",
        "script",
    )

    def __init__(
        self, node: TreeNode, owner: str, *, allow_empty: bool, condition: bool = False
    ) -> None:
        self._owner = owner
        self._allow_empty = allow_empty
        self._condition = condition
        text = node.config.input_ports.get(CODE)
        #: The blackboard key the code is read from, or None for a literal.
        self._key = blackboard_key(CODE, text) if text is not None else None
        #: True when the code is read from the blackboard on every tick.
        self.dynamic = self._key is not None
        #: Invariant: ``script`` is the compiled form of ``_text`` (None for ``""``).
        self._text = ""
        self.script: CompiledScript | None = None
        self._load(self._read(node, LogicError))

    def current(self, node: TreeNode) -> CompiledScript | None:
        """The script ``node`` (the owner) runs now: re-read from the blackboard when the
        code is dynamic.

        Raises:
            ScriptError: the entry holding the code is missing or empty.
            ScriptSyntaxError: the new code does not parse.
        """
        if self.dynamic:
            try:
                text = self._read(node, ScriptError)
                if text != self._text:
                    self._load(text)
            except ScriptError as exc:
                node._locate_script_error(exc, None, CODE)
                raise
            except ScriptSyntaxError as exc:
                raise exc.located(node._attribute_location(CODE)) from None
        return self.script

    def _read(self, node: TreeNode, error: type[LogicError] | type[ScriptError]) -> str:
        key = self._key
        if key is not None:
            # Fast path that skips get_input: the port is untyped or a string.
            entry = node.config.blackboard.get_entry(key)
            if entry is None or entry.value is EMPTY:
                state = "missing" if entry is None else "empty"
                raise error(f"Missing port [{CODE}] in {self._owner} (entry [{key}] is {state})")
            return code_as_text(entry.value)
        try:
            value = node.get_input(CODE)
        except BlackboardError as exc:
            raise error(f"Missing port [{CODE}] in {self._owner} ({exc})") from None
        return code_as_text(value)

    def _load(self, text: str) -> None:
        if text == "":
            if not self._allow_empty:
                raise ScriptSyntaxError("Empty Script", text, 0)
            script = None
        else:
            script = parse_script(text)  # all-blank code: "Empty Script"
            if self._condition:
                check_condition(script.program)
        self.script = script
        self._text = text
