"""ScriptNode: the ``Script`` action (BT.CPP actions/script_node.h)."""

from __future__ import annotations

__all__ = ("ScriptNode",)

from typing import ClassVar

from ...errors import ScriptError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..leaf import SyncActionNode
from ..tree_node import NodeConfig
from ._script_code import CODE, ScriptCode

SUCCESS = NodeStatus.SUCCESS


class ScriptNode(SyncActionNode):
    """Runs a script for its side effects on the blackboard, then returns SUCCESS.

    - the script runs -> SUCCESS; its value is ignored (spec §2.7);
    - the script raises -> the error leaves the tick as a ``NodeExecutionError`` naming this
      node (e.g. "Variable not found: a");
    - ``code=""`` -> SUCCESS, doing nothing;
    - ``code="{key}"`` -> the script text is read from the blackboard on every tick and
      parsed again only when it changed.

    Load errors, raised when the tree is created: no ``code`` ("Missing port [code] in
    Script"), ``code="{key}"`` whose entry is missing or empty at that moment (the same
    message), a syntax error (the parser's message with a caret under the bad token), code
    made only of blanks ("Empty Script").

    Example::

        <Script code="battery := 100; msg := 'ready'"/>
        <Script code="{program}"/>

    Ports:
        code (str, required): the script to run; a literal or a ``{key}`` holding its text.

    Halt: resets the status only; the compiled script is kept.

    Differs from BT.CPP: ``code="{key}"`` whose text later becomes ``""`` does nothing
    (BT.CPP 4.10 then fails with "Empty Script"); ``""`` means "no script" in every case.
    """

    ports: ClassVar[PortsList] = (
        input_port(CODE, str, description="Piece of code that can be parsed"),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._code = ScriptCode(self, "Script", allow_empty=True)

    def tick(self) -> NodeStatus:
        code = self._code
        script = code.current(self) if code.dynamic else code.script
        if script is not None:
            config = self.config
            try:
                script(config.blackboard, config.enums)
            except ScriptError as exc:
                self._locate_script_error(exc, script, CODE)
                raise
        return SUCCESS
