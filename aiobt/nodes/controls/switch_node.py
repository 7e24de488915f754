"""SwitchNode: the ``Switch2`` ... ``Switch6`` controls, a branch chosen by comparing a value
with N cases (BT.CPP include/behaviortree_cpp/controls/switch_node.h,
src/controls/switch_node.cpp)."""

from __future__ import annotations

__all__ = (
    "Switch2Node",
    "Switch3Node",
    "Switch4Node",
    "Switch5Node",
    "Switch6Node",
    "SwitchNode",
    "check_string_equality",
)

from collections.abc import Mapping
from typing import ClassVar, Final

from ...convert import parse_double_exact, parse_int_exact
from ...errors import BlackboardError, LogicError
from ...ports import input_port
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig

RUNNING = NodeStatus.RUNNING
SKIPPED = NodeStatus.SKIPPED

VARIABLE: Final = "variable"

_INT_MIN: Final = -(2**31)
_INT_MAX: Final = 2**31 - 1
#: Two reals are equal when they differ by at most the epsilon of a C float (2**-23).
_EPSILON: Final = 2.0**-23


# The whole-string forms std::from_chars accepts (GCC >= 11, the platform of the spec): an
# optional '-' (never '+'), no surrounding spaces; a 32-bit int; a double in the "general"
# format, or inf / infinity / nan / nan(chars) in any case. Text out of range (a 5,000-digit
# number) is no number at all: it matches only an identical string.
def _to_int(text: str, enums: Mapping[str, int]) -> int | None:
    value = enums.get(text)
    if value is not None:
        return value
    number = parse_int_exact(text)
    return number if number is not None and _INT_MIN <= number <= _INT_MAX else None


def _to_real(text: str, enums: Mapping[str, int]) -> float | None:
    value = enums.get(text)
    if value is not None:
        return float(value)
    return parse_double_exact(text)


def check_string_equality(first: str, second: str, enums: Mapping[str, int]) -> bool:
    """Whether a Switch ``variable`` matches a case (BT.CPP 4.10 rules).

    Equal when the strings are identical; else when both are whole 32-bit integers (an enum
    name counts as its value) with the same value; else when both are whole reals (or enum
    names) that differ by at most the epsilon of a C float. So ``"01"`` matches ``"1"``,
    ``"1.0"`` matches ``"1"``, ``"2.50"`` matches ``"2.5"``; ``" 1"`` and ``"1abc"`` do not
    match ``"1"`` (BT.CPP 4.8 accepted numeric prefixes; 4.10 does not, #1178).
    """
    if first == second:
        return True
    first_int = _to_int(first, enums)
    if first_int is not None:
        second_int = _to_int(second, enums)
        if second_int is not None and first_int == second_int:
            return True
    first_real = _to_real(first, enums)
    if first_real is None:
        return False
    second_real = _to_real(second, enums)
    return second_real is not None and abs(first_real - second_real) <= _EPSILON


class SwitchNode(ControlNode):
    """The base of ``Switch2`` ... ``Switch6``: ticks the child of the first case equal to
    ``variable``, or the last child (the default) when none is.

    The comparison is ``check_string_equality``: identical strings, or equal integers, or
    equal reals (scripting enum names count as their values). ``variable`` and the cases are
    read on every tick; a ``variable`` that cannot be read (a missing blackboard entry)
    selects the default, a case that cannot be read is passed over.

    - the selected child differs from the one that was RUNNING -> that one is halted first.
    - child RUNNING -> return RUNNING, remembering which child runs.
    - child SUCCESS / FAILURE -> reset every child and return its result.
    - child SKIPPED -> return SKIPPED (the other children are left as they are).

    There must be exactly N + 1 children, checked at the first tick: ``LogicError`` "Wrong
    number of children in SwitchNode; must be (num_cases + default)". Unlike the other
    controls, a Switch does not set itself RUNNING before ticking its child.

    Example::

        <Switch3 variable="{mode}" case_1="1" case_2="42" case_3="MANUAL">
            <ActionA/>
            <ActionB/>
            <ActionC/>
            <Default/>
        </Switch3>

    Ports:
        variable (str, required): the value to compare with the cases.
        case_1 ... case_N (str, required): the value that selects child 1 ... N.

    Halt: halts the RUNNING child, resets every child and forgets which child ran.
    """

    #: The number N of cases; there are N + 1 children, the last one is the default.
    num_cases: ClassVar[int] = 0
    #: ``("case_1", ..., "case_N")``.
    case_keys: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        cls.case_keys = tuple(f"case_{i}" for i in range(1, cls.num_cases + 1))
        cls.ports = (
            # Without descriptions, as BT.CPP declares them (its node models show none).
            input_port(VARIABLE, str),
            *(input_port(key, str) for key in cls.case_keys),
        )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The index of the child that returned RUNNING last, else -1.
        self._running_child = -1

    def _select(self) -> int:
        try:
            variable = self.get_input(VARIABLE)
        except BlackboardError:
            return self.num_cases
        variable = variable if isinstance(variable, str) else str(variable)
        enums = self.config.enums
        for index, key in enumerate(self.case_keys):
            try:
                case = self.get_input(key)
            except BlackboardError:
                continue
            if check_string_equality(variable, case if isinstance(case, str) else str(case), enums):
                return index
        return self.num_cases

    def tick(self) -> NodeStatus:
        children = self.children
        if len(children) != self.num_cases + 1:
            raise LogicError(
                "Wrong number of children in SwitchNode; must be (num_cases + default)"
            )
        match = self._select()
        running = self._running_child
        if running != -1 and running != match:
            self.halt_child(running)
        result = children[match].execute_tick()
        if result is SKIPPED:
            self._running_child = -1
            return SKIPPED
        if result is RUNNING:
            self._running_child = match
        else:
            self.reset_children()
            self._running_child = -1
        return result

    def halt(self) -> None:
        self._running_child = -1
        ControlNode.halt(self)


class Switch2Node(SwitchNode):
    """``Switch2``: two cases and a default (see ``SwitchNode``).

    Example::

        <Switch2 variable="{v}" case_1="a" case_2="b"><A/><B/><Default/></Switch2>

    Ports: ``variable``, ``case_1``, ``case_2`` (str, required).

    Halt: as ``SwitchNode``.
    """

    num_cases: ClassVar[int] = 2


class Switch3Node(SwitchNode):
    """``Switch3``: three cases and a default (see ``SwitchNode``).

    Example::

        <Switch3 variable="{v}" case_1="1" case_2="2" case_3="3"><A/><B/><C/><D/></Switch3>

    Ports: ``variable``, ``case_1`` ... ``case_3`` (str, required).

    Halt: as ``SwitchNode``.
    """

    num_cases: ClassVar[int] = 3


class Switch4Node(SwitchNode):
    """``Switch4``: four cases and a default (see ``SwitchNode``).

    Example::

        <Switch4 variable="{v}" case_1="1" case_2="2" case_3="3" case_4="4">
            <A/><B/><C/><D/><Default/>
        </Switch4>

    Ports: ``variable``, ``case_1`` ... ``case_4`` (str, required).

    Halt: as ``SwitchNode``.
    """

    num_cases: ClassVar[int] = 4


class Switch5Node(SwitchNode):
    """``Switch5``: five cases and a default (see ``SwitchNode``).

    Example::

        <Switch5 variable="{v}" case_1="1" case_2="2" case_3="3" case_4="4" case_5="5">
            <A/><B/><C/><D/><E/><Default/>
        </Switch5>

    Ports: ``variable``, ``case_1`` ... ``case_5`` (str, required).

    Halt: as ``SwitchNode``.
    """

    num_cases: ClassVar[int] = 5


class Switch6Node(SwitchNode):
    """``Switch6``: six cases and a default (see ``SwitchNode``).

    Example::

        <Switch6 variable="{v}" case_1="1" case_2="2" case_3="3" case_4="4" case_5="5"
                 case_6="6">
            <A/><B/><C/><D/><E/><F/><Default/>
        </Switch6>

    Ports: ``variable``, ``case_1`` ... ``case_6`` (str, required).

    Halt: as ``SwitchNode``.
    """

    num_cases: ClassVar[int] = 6
