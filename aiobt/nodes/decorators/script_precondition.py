"""PreconditionNode: the ``Precondition`` decorator (BT.CPP decorators/script_precondition.h)."""

from __future__ import annotations

__all__ = ("PreconditionNode",)

from collections.abc import Callable
from typing import ClassVar, Final

from ...convert import convert_from_string
from ...errors import BlackboardError, LogicError, ScriptError, ScriptSyntaxError
from ...ports import PortsList, blackboard_key, input_port
from ...script import parse_script, to_bool
from ...script.lint import check_condition
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

IF: Final = "if"
ELSE: Final = "else"

_Script = Callable[..., object]


def _parse_condition(code: str) -> _Script:
    script = parse_script(code)
    check_condition(script.program)
    return script


class PreconditionNode(DecoratorNode):
    """Ticks its child while the script ``if`` is true; otherwise returns ``else``.

    ``if`` is evaluated on every tick, also while the child is RUNNING (the seed page: "use
    the <Precondition> decorator node ... when you need a condition to be checked on every
    tick"):

    - ``if`` true -> the child is ticked; the node returns what the child returns (a
      completed child is reset);
    - ``if`` false -> the child is not ticked; if it was RUNNING it is halted first (its
      task cancelled and cleaned up, its ``_onHalted`` run); the node returns ``else``
      (FAILURE by default; ``else="RUNNING"`` keeps the node RUNNING and checks ``if`` again
      on the next tick, restarting the child once it is true; ``else="IDLE"`` is an error).

    ``if`` is parsed when the tree is created: a syntax error or a missing ``if`` ("Missing
    parameter [if] in Precondition") fails the load. ``if="{key}"`` takes the script from
    the blackboard: the entry must hold it when the tree is created, and a changed text is
    parsed again on the next tick. ``else`` is read on every tick: a value that is not a
    status name -> error "Missing parameter [else] in Precondition" when ticked.

    Example::

        <ReactiveSequence>
            <Precondition if="battery_ok" else="RUNNING">
                <MoveToGoal/>
            </Precondition>
        </ReactiveSequence>

    Ports:
        if (str, required): the condition script.
        else (NodeStatus, default FAILURE): what to return when ``if`` is false.

    Halt: halts the child if it is RUNNING and resets it.

    Differs from BT.CPP: BT.CPP 4.10 evaluates ``if`` only until the child has started and
    then ticks the child to its end whatever ``if`` says (and keeps that "started" state
    across a halt). aiobt follows the seed page, which ranks above BT.CPP for this project:
    the condition is checked on every tick and a false one stops the running child.
    """

    # `else` is declared without a type on purpose: BT.CPP gives enum-typed ports no string
    # converter, so a bad literal such as else="MAYBE" fails when the node is ticked, not
    # when the tree is loaded. The text is converted to a NodeStatus here, in _read_else().
    ports: ClassVar[PortsList] = (
        input_port(IF, str),
        input_port(
            ELSE, None, FAILURE, "Return status if condition is false", type_name="BT::NodeStatus"
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        raw = config.input_ports.get(IF)
        #: The blackboard key holding the script, or None when it is written in the XML.
        self._if_key = blackboard_key(IF, raw) if raw is not None else None
        self._if_text = self._read_if(LogicError)
        self._script: _Script = _parse_condition(self._if_text)
        raw_else = config.input_ports.get(ELSE)
        #: Cached `else` when it cannot change (a literal or the default); read on each
        #: tick otherwise.
        self._else_fixed = raw_else is None or blackboard_key(ELSE, raw_else) is None
        self._else: NodeStatus | None = None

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
                try:
                    self._script = _parse_condition(text)
                except ScriptSyntaxError as exc:
                    raise exc.located(self._attribute_location(IF)) from None
                self._if_text = text
        else_status = self._else
        if else_status is None:
            else_status = self._read_else()
        config = self.config
        child = self.child
        script = self._script
        try:
            passed = to_bool(script(config.blackboard, config.enums))
        except ScriptError as exc:
            self._locate_script_error(exc, script, IF)
            raise
        if not passed:
            if child.status is RUNNING:
                self.reset_child()  # halts it: cleanup, then its _onHalted
            if else_status is IDLE:
                self.set_status(IDLE)  # raises the "not allowed to set IDLE" error
            return else_status
        result = child.execute_tick()
        if result is SUCCESS or result is FAILURE:
            self.reset_child()
        return result
