"""The semantics of every script operator, once (BT.CPP scripting/operators.hpp).

The compiled code (see ``compiler.py``) inlines the common cases (two floats, a float and a
small int, two strings) and calls these helpers for everything else, so the rules of spec
§2.4-2.6 live here and only here:

* Values: :data:`~aiobt.blackboard.EMPTY`, numbers (``int`` family: int, bool, IntEnum =
  BT.CPP's int64; ``float`` = double), strings, and other objects.
* Arithmetic, logic and comparison results are floats (comparisons and logic are computed as
  Python bools by the compiled code and handed out as 1.0 / 0.0).
* An int beyond +-(2**53 - 1) used as a number raises "Loss of precision ...".
* ``&&`` and ``||`` evaluate both sides; only 0 and 1 are integer booleans; strings are not
  booleans.

Differs from BT.CPP: ``..`` of two numbers concatenates their texts (BT.CPP gives an empty
value), and numbers print with :func:`aiobt.convert.number_to_string`.
"""

from __future__ import annotations

__all__ = (
    "EPSILON",
    "assign",
    "binary",
    "compare",
    "compound",
    "create_entry",
    "enum_value",
    "existing_entry",
    "find_entry",
    "logic",
    "negate",
    "not_assignable",
    "read",
    "ternary_test",
    "to_bool",
    "unary",
)

import math
from collections.abc import Mapping
from enum import IntEnum
from typing import Final

from aiobt.blackboard import EMPTY, Blackboard, Entry, is_strongly_typed, type_name
from aiobt.convert import (
    DOUBLE_2_63,
    copy_into,
    number_to_bool,
    number_to_string,
    parse_double_prefix,
    to_double,
    to_int64,
)
from aiobt.errors import BlackboardError, ScriptError

#: The tolerance of ``==`` and ``!=`` between numbers: float (not double) epsilon, as BT.CPP.
EPSILON: Final = 1.1920928955078125e-07


def _vtype(value: object) -> str:
    """The name of a value's type in messages."""
    if value is EMPTY:
        return "empty"
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, IntEnum):
        return type(value).__name__
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "str"
    return type(value).__name__


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float))


def _to_double(value: int | float) -> float:
    """A number as a double, refusing integers a double cannot hold exactly."""
    try:
        return to_double(value)
    except ValueError as exc:
        raise ScriptError(str(exc)) from None


def _string_to_double(text: str, enums: Mapping[str, int] | None) -> float:
    """BT.CPP ``StringToDouble``: 'true', 'false', an enum name, else a numeric prefix."""
    if text == "true":
        return 1.0
    if text == "false":
        return 0.0
    if enums is not None and text in enums:
        return float(enums[text])
    value = parse_double_prefix(text)
    if value is None:
        raise ScriptError(f"Any failed string to number conversion: '{text}'")
    return value


def _to_text(value: object) -> str:
    if isinstance(value, str):
        return str(value)
    if isinstance(value, (int, float)):
        return number_to_string(value)
    raise ScriptError(
        f"[Any::convert]: no known safe conversion between [{_vtype(value)}] and [str]"
    )


def _not_initialized(side: str, op: str) -> ScriptError:
    return ScriptError(f"The {side} operand of the operator [{op}] is not initialized")


# -- expressions ----------------------------------------------------------------------------


def binary(op: str, left: object, right: object) -> object:
    """``left op right`` for ``+ - * / .. & | ^`` (both already evaluated)."""
    if left is EMPTY:
        raise _not_initialized("left", op)
    if right is EMPTY:
        raise _not_initialized("right", op)
    if isinstance(left, (int, float)) and isinstance(right, (int, float)):
        if op == "..":
            return number_to_string(left) + number_to_string(right)
        lv = _to_double(left)
        rv = _to_double(right)
        if op == "+":
            return lv + rv
        if op == "-":
            return lv - rv
        if op == "*":
            return lv * rv
        if op == "/":
            return _divide(lv, rv)
        try:
            li = to_int64(left)
            ri = to_int64(right)
        except ValueError:
            raise ScriptError(
                f"Binary operators are not allowed if one of the operands is not an integer "
                f"([{op}] with {number_to_string(left)} and {number_to_string(right)})"
            ) from None
        if op == "&":
            return float(li & ri)
        if op == "|":
            return float(li | ri)
        return float(li ^ ri)
    left_str = isinstance(left, str)
    right_str = isinstance(right, str)
    if op == "+" and left_str and right_str:
        return str(left) + str(right)
    if (
        op == ".."
        and (left_str or right_str)
        and (left_str or _is_number(left))
        and (right_str or _is_number(right))
    ):
        return _to_text(left) + _to_text(right)
    raise ScriptError(f"Operation not permitted: [{_vtype(left)}] {op} [{_vtype(right)}]")


def _divide(lv: float, rv: float) -> float:
    """IEEE division: x/0 is +-inf, 0/0 and nan/0 are nan."""
    if rv != 0.0:
        return lv / rv
    if lv == 0.0 or lv != lv:
        return math.nan
    return math.copysign(math.inf, lv) * math.copysign(1.0, rv)


def logic(op: str, left: object, right: object) -> bool:
    """``left && right`` / ``left || right``: both operands must be booleans as numbers."""
    if left is EMPTY:
        raise _not_initialized("left", op)
    if right is EMPTY:
        raise _not_initialized("right", op)
    if isinstance(left, (int, float)) and isinstance(right, (int, float)):
        _to_double(left)
        _to_double(right)
        try:
            lb = number_to_bool(left)
            rb = number_to_bool(right)
        except ValueError:
            raise ScriptError(
                f"Logic operators are not allowed if one of the operands is not castable to "
                f"bool ([{op}] with {number_to_string(left)} and {number_to_string(right)})"
            ) from None
        return (lb and rb) if op == "&&" else (lb or rb)
    raise ScriptError(f"Operation not permitted: [{_vtype(left)}] {op} [{_vtype(right)}]")


def unary(op: str, operand: object) -> float:
    """``-x`` and ``~x``."""
    if isinstance(operand, (int, float)):
        value = _to_double(operand)
        if op == "-":
            return -value
        if not (-DOUBLE_2_63 <= value < DOUBLE_2_63):
            raise ScriptError("Number out of range for bitwise operation")
        return float(~int(value))
    raise _unary_error(op, operand)


def negate(operand: object) -> bool:
    """``!x``: True when the number is 0."""
    if isinstance(operand, (int, float)):
        return _to_double(operand) == 0.0
    raise _unary_error("!", operand)


def _unary_error(op: str, operand: object) -> ScriptError:
    if operand is EMPTY:
        return ScriptError(f"The operand of the operator [{op}] is not initialized")
    if isinstance(operand, str):
        return ScriptError(f"Invalid operator for std::string: [{op}] applied to a string")
    return ScriptError(f"Invalid operator [{op}] for a value of type [{_vtype(operand)}]")


def compare(op: str, left: object, right: object, enums: Mapping[str, int] | None) -> bool:
    """One pair of a comparison chain."""
    if left is EMPTY:
        raise _not_initialized("left", op)
    if right is EMPTY:
        raise _not_initialized("right", op)
    lv: float | str
    rv: float | str
    if isinstance(left, (int, float)):
        lv = _to_double(left)
        if isinstance(right, (int, float)):
            rv = _to_double(right)
        elif isinstance(right, str):
            rv = _string_to_double(right, enums)
        else:
            raise _mix_error(left, right)
    elif isinstance(left, str):
        if isinstance(right, str):
            lv, rv = str(left), str(right)
        elif isinstance(right, (int, float)):
            lv = _string_to_double(left, enums)
            rv = _to_double(right)
        else:
            raise _mix_error(left, right)
    else:
        raise _mix_error(left, right)
    if isinstance(lv, float) and isinstance(rv, float):
        if op == "==":
            return abs(lv - rv) <= EPSILON
        if op == "!=":
            return not abs(lv - rv) <= EPSILON
    elif op == "==":
        return lv == rv
    elif op == "!=":
        return lv != rv
    # BT.CPP tests the negation ("if lv >= rv: false"), so every ordering with NaN is true.
    if op == "<":
        return not lv >= rv  # type: ignore[operator]
    if op == ">":
        return not lv <= rv  # type: ignore[operator]
    if op == "<=":
        return not lv > rv  # type: ignore[operator]
    return not lv < rv  # type: ignore[operator]


def _mix_error(left: object, right: object) -> ScriptError:
    return ScriptError(
        f"Can't mix different types in Comparison. Left operand [{_vtype(left)}] right "
        f"operand [{_vtype(right)}]"
    )


def ternary_test(condition: object) -> bool:
    """The condition of ``c ? a : b``: BT.CPP ``cast<double>() != 0`` (a string must be
    numeric: ``'1'`` is true, ``'x'`` raises)."""
    if isinstance(condition, (int, float)):
        return _to_double(condition) != 0.0
    if isinstance(condition, str):
        value = parse_double_prefix(condition)
        if value is None:
            raise ScriptError(f"Any failed string to number conversion: '{condition}'")
        return value != 0.0
    if condition is EMPTY:
        raise ScriptError("Any::cast failed because it is empty (ternary condition)")
    raise ScriptError(
        f"[Any::convert]: no known safe conversion between [{_vtype(condition)}] and [float]"
    )


def to_bool(value: object) -> bool:
    """A script result as a boolean, for ScriptCondition and the pre-conditions (spec §2.4).

    Floats: non-zero is true (NaN too), negative ones are refused. Integers (int, bool,
    IntEnum): only 0 and 1.

    Raises:
        ScriptError: an integer other than 0 and 1 ("Implicit casting to bool is not
            allowed"), a negative number, a string, another type, or an empty value.
    """
    if type(value) is float and value >= 0.0:
        return value != 0.0
    if value is True:
        return True
    if value is False:
        return False
    if isinstance(value, (int, float)):
        try:
            return number_to_bool(value)
        except ValueError as exc:
            raise ScriptError(str(exc)) from None
    if value is EMPTY:
        raise ScriptError("Any::cast failed because it is empty")
    raise ScriptError(
        f"[Any::convert]: no known safe conversion between [{_vtype(value)}] and [bool]"
    )


# -- names and entries ----------------------------------------------------------------------


def enum_value(enums: Mapping[str, int], key: str) -> float:
    """A scripting enum read in a script: its value as a double."""
    return float(enums[key])


def find_entry(bb: Blackboard, key: str) -> Entry:
    """The entry a script reads (remapping, autoremap, ``@``)."""
    entry = bb.get_entry(key)
    if entry is None:
        raise ScriptError(f"Variable not found: {key}")
    return entry


def read(bb: Blackboard, key: str, enums: Mapping[str, int] | None) -> object:
    """The value of the name ``key``: a scripting enum first, else the blackboard entry."""
    if enums and key in enums:
        return float(enums[key])
    return find_entry(bb, key).value


def create_entry(bb: Blackboard, key: str) -> Entry:
    """The entry of ``key := ...``, created generic and empty when missing."""
    entry = bb.get_entry(key)
    if entry is not None:
        return entry
    try:
        return bb.create_entry(key)
    except BlackboardError as exc:
        raise ScriptError(str(exc)) from None


def existing_entry(bb: Blackboard, key: str, op: str) -> Entry:
    """The entry of ``key = ...`` and of the compound assignments, which must exist."""
    entry = bb.get_entry(key)
    if entry is None:
        raise ScriptError(
            f"The blackboard entry [{key}] doesn't exist, yet.\n"
            f"If you want to create a new one, use the operator [:=] instead of [{op}]"
        )
    return entry


def not_assignable(op: str) -> None:
    """Raise: the left side of an assignment is not a name."""
    raise ScriptError(f"Assignment left operand not a blackboard entry (operator [{op}])")


def _entry_type_name(entry: Entry) -> str:
    if entry.value is not EMPTY:
        return _vtype(entry.value)
    return type_name(entry.type)


def assign(
    entry: Entry, value: object, key: str, op: str, enums: Mapping[str, int] | None
) -> object:
    """``key := value`` / ``key = value`` on an existing entry (spec §2.6.4); returns the new
    value."""
    if value is EMPTY:
        raise _not_initialized("right", op)
    current = entry.value
    if current is EMPTY and not is_strongly_typed(entry.type):
        entry.value = value
    elif isinstance(value, str) and not isinstance(current, str):
        converter = entry.converter
        if converter is not None:
            try:
                entry.value = converter(value)
            except ValueError as exc:
                raise ScriptError(str(exc)) from None
        elif isinstance(current, (int, float)):
            entry.value = _string_to_double(value, enums)
        else:
            name = _entry_type_name(entry)
            raise ScriptError(
                f"Error assigning a value to entry [{key}] with type [{name}]. \n"
                f"The right operand is a string, can't convert to {name}"
            )
    else:
        try:
            entry.value = copy_into(value, current)
        except ValueError:
            raise ScriptError(
                f"Error assigning a value to entry [{key}] with type "
                f"[{_entry_type_name(entry)}]. \nThe right operand has type [{_vtype(value)}] "
                f"and can't be converted to [{_entry_type_name(entry)}]"
            ) from None
    entry.sequence_id += 1
    return entry.value


def compound(
    entry: Entry, value: object, key: str, op: str, enums: Mapping[str, int] | None
) -> object:
    """``key += value`` etc. (spec §2.6.5); returns the new value."""
    if value is EMPTY:
        raise _not_initialized("right", op)
    current = entry.value
    if current is EMPTY:
        raise _not_initialized("left", op)
    result: object
    if isinstance(value, (int, float)):
        if not isinstance(current, (int, float)):
            raise ScriptError(
                f"This Assignment operator can't be used with a non-numeric type "
                f"([{key}] holds a [{_vtype(current)}])"
            )
        lv = _to_double(current)
        rv = _to_double(value)
        if op == "+=":
            result = lv + rv
        elif op == "-=":
            result = lv - rv
        elif op == "*=":
            result = lv * rv
        else:
            result = _divide(lv, rv)
    elif isinstance(value, str):
        if op != "+=":
            raise ScriptError(f"Operator not supported for strings: [{op}]")
        result = _to_text(current) + value
    else:
        raise ScriptError(f"Operator [{op}] not supported for a value of type [{_vtype(value)}]")
    try:
        entry.value = copy_into(result, current)
    except ValueError as exc:
        raise ScriptError(
            f"{exc}: can't store a [{_vtype(result)}] into entry [{key}] of type "
            f"[{_entry_type_name(entry)}]"
        ) from None
    entry.sequence_id += 1
    return entry.value
