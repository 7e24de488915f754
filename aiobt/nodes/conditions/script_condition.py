"""ScriptCondition: the ``ScriptCondition`` condition (BT.CPP actions/script_condition.h;
aiobt files it under conditions/, by NodeType)."""

from __future__ import annotations

__all__ = ("ScriptCondition",)

from typing import ClassVar

from ...errors import ScriptError
from ...ports import PortsList, input_port
from ...script import to_bool
from ...status import NodeStatus
from ..actions._script_code import CODE, ScriptCode
from ..leaf import ConditionNode
from ..tree_node import NodeConfig

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE


class ScriptCondition(ConditionNode):
    """Evaluates a script and tests its value: SUCCESS if true, FAILURE if false.

    - the value of the last statement is true -> SUCCESS;
    - it is false -> FAILURE;
    - it is not a boolean under the rules of spec §2.4 (an integer other than 0 and 1, a
      string, e.g. ``code="'true'"`` or ``code="2"``) -> the conversion error leaves the
      tick as a ``NodeExecutionError``, like any error the script raises;
    - ``code="{key}"`` -> the script text is read from the blackboard on every tick and
      parsed again only when it changed; a number held there is used as its text
      (``1`` -> SUCCESS).

    Load errors, raised when the tree is created: no ``code`` ("Missing port [code] in
    ScriptCondition"), ``code="{key}"`` whose entry is missing or empty at that moment (the
    same message), a syntax error (with a caret), ``code=""`` or only blanks ("Empty
    Script").

    Example::

        <ScriptCondition code="battery > 20 && !charging"/>

    Ports:
        code (any, required): the script to evaluate; a literal or a ``{key}`` holding its
            text.

    Halt: resets the status only; the compiled script is kept.

    Differs from BT.CPP: ``code=""`` is a load error ("Empty Script"); BT.CPP loads it and
    fails on every tick with ``bad_function_call``.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            CODE,
            description="Piece of code that can be parsed. Must return false or true",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._code = ScriptCode(self, "ScriptCondition", allow_empty=False, condition=True)

    def tick(self) -> NodeStatus:
        code = self._code
        script = code.current(self) if code.dynamic else code.script
        # Invariant: allow_empty=False, so a ScriptCode always holds a script here.
        assert script is not None, "this is a bug in aiobt, please report it"
        config = self.config
        try:
            value = script(config.blackboard, config.enums)
            # to_bool's first case inline: a comparison or a logic operator gives 1.0 / 0.0.
            if type(value) is float and value >= 0.0:
                return SUCCESS if value != 0.0 else FAILURE
            return SUCCESS if to_bool(value) else FAILURE
        except ScriptError as exc:
            self._locate_script_error(exc, script, CODE)
            raise
