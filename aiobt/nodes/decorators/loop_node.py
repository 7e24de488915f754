"""LoopNode: the ``LoopInt``, ``LoopDouble``, ``LoopString`` and ``LoopBool`` decorators
(BT.CPP decorators/loop_node.h, ``LoopNode<T>``)."""

from __future__ import annotations

__all__ = ("LoopBoolNode", "LoopDoubleNode", "LoopIntNode", "LoopNode", "LoopStringNode")

from collections import deque
from typing import ClassVar, Final

from ...blackboard import EMPTY
from ...convert import convert_from_string
from ...errors import BlackboardError, LogicError, PortError
from ...ports import PortsList, bidirectional_port, blackboard_key, input_port, output_port
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

QUEUE: Final = "queue"
IF_EMPTY: Final = "if_empty"
VALUE: Final = "value"


class LoopNode(DecoratorNode):
    """Pops one value of a queue per iteration into ``value`` and ticks its child with it.

    A tick that is not continuing a RUNNING child pops the next value, writes it to
    ``value`` and ticks the child:

    - child SUCCESS -> the child is reset, RUNNING (the next value is popped on the next
      tick: one iteration per tick, no wake-up);
    - child FAILURE -> the child is reset, FAILURE (the loop stops);
    - child RUNNING -> RUNNING; the next tick ticks the child again without popping;
    - child SKIPPED -> RUNNING (the value is consumed);
    - the queue is empty -> ``if_empty`` (SUCCESS by default; FAILURE and SKIPPED are
      usual; IDLE is an error), the child is not ticked. ``if_empty`` is read only then:
      a value that is not a status name -> error "Missing parameter [if_empty] in NAME".

    Where the queue comes from (``queue``):

    - ``queue="1;2;3"``: a literal ``;`` list, converted when the tree is created (a bad
      element fails the load); each run pops a fresh copy;
    - ``queue="{key}"``, the entry holds a ``collections.deque``: popped in place, shared
      with whoever else holds it (BT.CPP's ``SharedQueue<T>``), read again before each pop;
    - the entry holds a ``list`` or ``tuple``: copied on the first read of a run, the copy
      is popped;
    - the entry holds a ``str``: parsed as a ``;`` list on the first read of a run;
    - anything else, or an empty or missing entry -> error "NAME: port 'queue' must contain
      a deque, a list, a tuple or a ';' string".

    Example::

        <LoopDouble queue="1.0;2.0;3.0" value="{number}">
            <Action ID="PrintNumber" number="{number}"/>
        </LoopDouble>

    Ports:
        queue (untyped, in/out, required): the values, see above.
        if_empty (NodeStatus, default SUCCESS): status to return if the queue is empty:
            SUCCESS, FAILURE, SKIPPED.
        value (T, output): the value popped for the current iteration.

    Halt: halts the child if it is RUNNING and resets it; the next start copies the literal
    queue again (or reads the entry again).

    Differs from BT.CPP: after ``if_empty="SKIPPED"`` the node ends IDLE (see
    ``DecoratorNode``), so the next tick starts a new run (a literal queue is copied
    afresh); BT.CPP stays RUNNING and returns SKIPPED again until a parent halts it.
    """

    #: The XML ID, for messages (set on each concrete class).
    xml_id: ClassVar[str] = "Loop"
    #: The Python type of the elements: int, float, str or bool.
    element_type: ClassVar[type] = object
    #: ``list[element_type]``, for ``convert_from_string``.
    _list_type: ClassVar[object] = list

    @classmethod
    def provided_ports(cls) -> PortsList:
        return (
            bidirectional_port(QUEUE),
            # Untyped on purpose, like Precondition's `else`: BT.CPP gives enum-typed
            # ports no string converter, so a bad literal only fails when it is read.
            input_port(
                IF_EMPTY,
                None,
                SUCCESS,
                "Status to return if queue is empty: SUCCESS, FAILURE, SKIPPED",
                type_name="BT::NodeStatus",
            ),
            output_port(VALUE, cls.element_type),
        )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        raw = config.input_ports.get(QUEUE)
        if raw is None:
            raw = config.output_ports.get(QUEUE)
        if raw is None:
            raise LogicError(f"Missing port [{QUEUE}] in {self.xml_id}")
        #: The entry holding the queue, or None for a literal queue.
        self._queue_key = blackboard_key(QUEUE, raw)
        #: The literal queue, converted once; each run pops a copy.
        self._static: deque[object] | None = None
        if self._queue_key is None:
            try:
                self._static = deque(self._convert_list(raw))
            except ValueError as exc:
                raise PortError(
                    f'The port with name "{QUEUE}" and value "{raw}" can not be converted '
                    f"to deque[{self.element_type.__name__}] ({exc})"
                ) from None
        value_text = config.output_ports.get(VALUE)
        self._value_key = blackboard_key(VALUE, value_text) if value_text is not None else None
        raw_if_empty = config.input_ports.get(IF_EMPTY)
        self._if_empty_fixed = (
            raw_if_empty is None or blackboard_key(IF_EMPTY, raw_if_empty) is None
        )
        self._if_empty: NodeStatus | None = None
        #: The queue popped by the current run (None before its first read).
        self._current: deque[object] | None = None
        #: The child returned RUNNING on the last tick: tick it again without popping.
        self._child_running = False

    def _convert_list(self, text: str) -> list[object]:
        value = convert_from_string(text, self._list_type)
        assert isinstance(value, list)
        return value

    def _bind_queue(self, key: str) -> None:
        entry = self.config.blackboard.get_entry(key)
        value = EMPTY if entry is None else entry.value
        if isinstance(value, deque):
            self._current = value
        elif self._current is None:
            if isinstance(value, str):
                try:
                    self._current = deque(self._convert_list(value))
                except ValueError as exc:
                    raise BlackboardError(f"{self.xml_id}: port '{QUEUE}': {exc}", key) from None
            elif isinstance(value, (list, tuple)):
                self._current = deque(value)
            else:
                got = "an empty entry" if value is EMPTY else type(value).__name__
                raise BlackboardError(
                    f"{self.xml_id}: port '{QUEUE}' must contain a deque, a list, a tuple or "
                    f"a ';' string (the entry [{key}] holds {got})",
                    key,
                )

    def _read_if_empty(self) -> NodeStatus:
        try:
            value = self.get_input(IF_EMPTY)
        except BlackboardError:
            value = None
        if isinstance(value, str):
            try:
                value = convert_from_string(value, NodeStatus)
            except ValueError:
                value = None
        if not isinstance(value, NodeStatus):
            raise BlackboardError(f"Missing parameter [{IF_EMPTY}] in {self.xml_id}", IF_EMPTY)
        if self._if_empty_fixed:
            self._if_empty = value
        return value

    def tick(self) -> NodeStatus:
        child_running = self._child_running
        if self.status is IDLE:  # a new run
            child_running = self._child_running = False
            static = self._static
            self._current = None if static is None else deque(static)
        if not child_running:
            key = self._queue_key
            if key is not None:
                self._bind_queue(key)
            current = self._current
            if not current:
                result = self._if_empty
                if result is None:
                    result = self._read_if_empty()
                if result is IDLE:
                    self.set_status(IDLE)  # raises the "not allowed to set IDLE" error
                return result
            value = current.popleft()
            if self._value_key is not None:
                self.set_output(VALUE, value)
        if self.status is IDLE:
            self.set_status(RUNNING)
        child = self.child
        result = child.execute_tick()
        if result is RUNNING:
            self._child_running = True
            return RUNNING
        self._child_running = False
        if result is SUCCESS:
            child.reset_status()  # completed: nothing to halt
            return RUNNING
        if result is FAILURE:
            child.reset_status()  # completed: nothing to halt
            return FAILURE
        return RUNNING

    def halt(self) -> None:
        self._child_running = False
        super().halt()


class LoopIntNode(LoopNode):
    """``LoopInt``: a :class:`LoopNode` over ``int`` values (``value`` is an int port)."""

    xml_id = "LoopInt"
    element_type = int
    _list_type = list[int]


class LoopDoubleNode(LoopNode):
    """``LoopDouble``: a :class:`LoopNode` over ``float`` values."""

    xml_id = "LoopDouble"
    element_type = float
    _list_type = list[float]


class LoopStringNode(LoopNode):
    """``LoopString``: a :class:`LoopNode` over ``str`` values."""

    xml_id = "LoopString"
    element_type = str
    _list_type = list[str]


class LoopBoolNode(LoopNode):
    """``LoopBool``: a :class:`LoopNode` over ``bool`` values (``true;0;False``)."""

    xml_id = "LoopBool"
    element_type = bool
    _list_type = list[bool]
