"""PreconditionNode: the ``Precondition`` decorator (BT.CPP decorators/script_precondition.h)."""

from __future__ import annotations

__all__ = ("PreconditionNode",)

from collections.abc import Callable
from typing import ClassVar, Final

from ...convert import convert_from_string
from ...errors import BlackboardError, LogicError
from ...ports import PortsList, blackboard_key, input_port
from ...script import parse_script, to_bool
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

IF: Final = "if"
ELSE: Final = "else"

_Script = Callable[..., object]


class PreconditionNode(DecoratorNode):
    """Ticks its child only if the script ``if`` is true; otherwise returns ``else``.

    While the child has not been started (the node is IDLE, or ``if`` was false on the
    previous tick), every tick evaluates ``if``:

    - ``if`` false -> the child is not ticked; the node returns ``else`` (FAILURE by
      default; ``else="RUNNING"`` keeps the node RUNNING and checks ``if`` again on the
      next tick; ``else="IDLE"`` is an error);
    - ``if`` true -> the child is ticked, and the node returns what the child returns.

    Once the child is started, ``if`` is not evaluated again until the child completes:

    - child SUCCESS or FAILURE -> the child is reset, the same status; the next tick
      evaluates ``if`` again;
    - child RUNNING -> RUNNING;
    - child SKIPPED -> SKIPPED; the next tick evaluates ``if`` again.

    ``if`` is parsed when the tree is created: a syntax error or a missing ``if`` ("Missing
    parameter [if] in Precondition") fails the load. ``if="{key}"`` takes the script from
    the blackboard: the entry must hold it when the tree is created, and a changed text is
    parsed again on the next tick. ``else`` is read on every tick: a value that is not a
    status name -> error "Missing parameter [else] in Precondition" when ticked.

    Example::

        <Precondition if="battery_level > 20" else="RUNNING">
            <Action ID="MoveToGoal"/>
        </Precondition>

    Ports:
        if (str, required): the condition script.
        else (NodeStatus, default FAILURE): what to return when ``if`` is false.

    Halt: halts the child if it is RUNNING and resets it; ``if`` is evaluated again on the
    next tick.

    Differs from BT.CPP: a halt while the child was running clears the "child started"
    state, so ``if`` is evaluated on the next tick; BT.CPP keeps it, and the next activation
    ticks the child without checking ``if``. A SKIPPED child clears it too (the node ends
    IDLE after SKIPPED, see ``DecoratorNode``, so its run is over); BT.CPP keeps it.
    """

    #: While RUNNING it only ticks its RUNNING child: quiet when that child is.
    _forwards_quiet: ClassVar[bool] = True

    # `else` is declared without a type on purpose: BT.CPP gives enum-typed ports no string
    # converter, so a bad literal such as else="MAYBE" fails when the node is ticked, not
    # when the tree is loaded. The text is converted to a NodeStatus here, in _read_else().
    ports: ClassVar[PortsList] = (
        input_port(IF, str, description="The condition script"),
        input_port(ELSE, None, FAILURE, "Return status if condition is false"),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        raw = config.input_ports.get(IF)
        #: The blackboard key holding the script, or None when it is written in the XML.
        self._if_key = blackboard_key(IF, raw) if raw is not None else None
        self._if_text = self._read_if(LogicError)
        self._script: _Script = parse_script(self._if_text)
        raw_else = config.input_ports.get(ELSE)
        #: Cached `else` when it cannot change (a literal or the default); read on each
        #: tick otherwise.
        self._else_fixed = raw_else is None or blackboard_key(ELSE, raw_else) is None
        self._else: NodeStatus | None = None
        #: The child has been started and has not completed: `if` is not evaluated.
        self._child_running = False

    def _read_if(self, error: type[Exception]) -> str:
        try:
            text = self.get_input(IF)
        except BlackboardError:
            text = None
        if not isinstance(text, str):
            raise error(f"Missing parameter [{IF}] in Precondition")
        return text

    def _read_else(self) -> NodeStatus:
        try:
            value = self.get_input(ELSE)
        except BlackboardError:
            value = None
        if isinstance(value, str):
            try:
                value = convert_from_string(value, NodeStatus)
            except ValueError:
                value = None
        if not isinstance(value, NodeStatus):
            raise BlackboardError(f"Missing parameter [{ELSE}] in Precondition", ELSE)
        if self._else_fixed:
            self._else = value
        return value

    def tick(self) -> NodeStatus:
        if self._if_key is not None:
            text = self._read_if(BlackboardError)
            if text != self._if_text:
                self._script = parse_script(text)
                self._if_text = text
        else_status = self._else
        if else_status is None:
            else_status = self._read_else()
        if not self._child_running:
            config = self.config
            if not to_bool(self._script(config.blackboard, config.enums)):
                if else_status is IDLE:
                    self.set_status(IDLE)  # raises the "not allowed to set IDLE" error
                return else_status
            self._child_running = True
        child = self.child
        result = child.execute_tick()
        if result is SUCCESS or result is FAILURE:
            child.reset_status()  # completed: nothing to halt
            self._child_running = False
        elif result is SKIPPED:
            self._child_running = False  # the node ends IDLE: the run is over
        return result

    def halt(self) -> None:
        self._child_running = False
        super().halt()

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
