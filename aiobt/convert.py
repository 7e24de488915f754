"""BT.CPP's value rules, in one place: strings to typed values (src/basic_types.cpp
convertFromString), numbers between kinds (safe_any.hpp, convert_impl.hpp) and numbers to
strings.

Python types stand for the C++ types of BT.CPP: ``int`` is int64, ``float`` is double, ``str``
is std::string, ``bool`` is bool, an ``IntEnum`` subclass is a C++ enum, ``list[int]`` etc. are
``std::vector<...>``. Every function raises a plain ``ValueError`` whose message follows
BT.CPP's ("Can't convert string [S] to integer"); callers (the blackboard, ports, scripts) wrap
it in their own error. The blackboard, the port reads of every node, the scripting runtime and
the compiled scripts' inline fast paths all use these rules and constants, so they agree.
"""

from __future__ import annotations

__all__ = (
    "DOUBLE_2_63",
    "INT64_MAX",
    "INT64_MIN",
    "MAX_EXACT_INT",
    "cast_value",
    "check_int64",
    "convert_from_string",
    "converter_for",
    "converters_generation",
    "copy_into",
    "int_text",
    "is_casting_safe",
    "number_to_bool",
    "number_to_string",
    "parse_double_exact",
    "parse_double_prefix",
    "parse_int_exact",
    "parse_int_prefix",
    "parse_number_literal",
    "register_converter",
    "to_double",
    "to_int64",
)

import json
import math
import re
import typing
from collections.abc import Callable, Mapping
from enum import Enum, IntEnum
from types import GenericAlias
from typing import Any, Final

from aiobt._empty import EMPTY
from aiobt.status import NodeStatus

INT64_MIN: Final = -(2**63)
INT64_MAX: Final = 2**63 - 1
#: The largest integer a double holds exactly everywhere below it (2**53 - 1); BT.CPP refuses
#: to convert a larger integer to double ("Loss of precision ...").
MAX_EXACT_INT: Final = 2**53 - 1
#: 2**63 as a double: a double ``d`` converts to int64 when ``-DOUBLE_2_63 <= d < DOUBLE_2_63``.
DOUBLE_2_63: Final = 9223372036854775808.0
#: int64 has at most 19 decimal digits: a longer digit string (after its leading zeros) is out
#: of range. Checking the length first also keeps Python's ``int()`` away from digit strings
#: beyond its 4,300-digit limit.
_INT64_DIGITS: Final = 19

# std::from_chars(int64): an optional '-', then decimal digits; the longest prefix counts.
_INT_PREFIX: Final = re.compile(r"-?([0-9]+)")
# std::from_chars(double, chars_format::general) in the C locale: decimal mantissa with an
# optional well-formed exponent, or inf / infinity / nan / nan(chars), case-insensitive.
_DOUBLE_PREFIX: Final = re.compile(
    r"-?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
    r"|(?i:infinity|inf|nan(?:\([0-9A-Za-z_]*\))?))"
)
_NONZERO_DIGIT: Final = re.compile(r"[1-9]")
#: Integers shown in full in messages; longer ones are described by their size.
_SHOWN_DIGITS: Final = 40

_TRUE_TEXTS: Final = frozenset({"1", "true", "True", "TRUE"})
_FALSE_TEXTS: Final = frozenset({"0", "false", "False", "FALSE"})
_NODE_STATUS_NAMES: Final = {s.name: s for s in NodeStatus}

_custom_converters: dict[object, Callable[[str], object]] = {}


def int_text(value: int) -> str:
    """``value`` in decimal for a message, or its size when it is too long to show (Python
    refuses to print integers of more than 4,300 digits)."""
    if value.bit_length() <= _SHOWN_DIGITS * 3:
        return str(int(value))
    return f"<an integer of {value.bit_length()} bits>"


# -- text -> numbers ------------------------------------------------------------------------


def _int64_of_digits(sign: str, digits: str) -> int | None:
    significant = digits.lstrip("0")
    if len(significant) > _INT64_DIGITS:
        return None
    value = int(sign + (significant or "0"))
    return value if INT64_MIN <= value <= INT64_MAX else None


def parse_int_prefix(text: str) -> int | None:
    """The int64 value of the longest decimal prefix of ``text``, like ``std::from_chars``.

    Returns None when there is no prefix or the value does not fit in int64.
    """
    m = _INT_PREFIX.match(text)
    if m is None:
        return None
    return _int64_of_digits("-" if text[0] == "-" else "", m.group(1))


def parse_int_exact(text: str) -> int | None:
    """The int64 value of ``text`` when the whole text is a decimal integer (``"-7"``,
    ``"007"``), else None (``" 7"``, ``"+7"``, ``"7x"``, beyond int64)."""
    m = _INT_PREFIX.match(text)
    if m is None or m.end() != len(text):
        return None
    return _int64_of_digits("-" if text[0] == "-" else "", m.group(1))


def _double_of(s: str) -> float | None:
    body = s.lstrip("-").lower()
    if body.startswith("nan"):
        return -math.nan if s.startswith("-") else math.nan
    value = float("-inf" if s.startswith("-") else "inf") if body.startswith("inf") else float(s)
    if math.isinf(value) and not body.startswith("inf"):
        return None  # overflow: from_chars reports result_out_of_range
    if value == 0.0 and _NONZERO_DIGIT.search(s.split("e")[0].split("E")[0]):
        return None  # underflow to zero
    return value


def parse_double_prefix(text: str) -> float | None:
    """The double value of the longest numeric prefix of ``text``, like ``std::from_chars``.

    No leading space, no '+', no hex; ``"1,5"`` gives 1.0. Returns None when there is no
    prefix or the value is out of the double range (overflow, or underflow to zero).
    """
    m = _DOUBLE_PREFIX.match(text)
    return None if m is None else _double_of(m.group())


def parse_double_exact(text: str) -> float | None:
    """The double value of ``text`` when the whole text is a number (``"1e3"``, ``".5"``,
    ``"inf"``, ``"nan"``), else None (``"1,5"``, ``" 1"``, out of the double range)."""
    m = _DOUBLE_PREFIX.match(text)
    if m is None or m.end() != len(text):
        return None
    return _double_of(text)


def parse_number_literal(text: str) -> int | float | None:
    """The number a SubTree literal port stands for (BT.CPP 4.10 xml_parsing.cpp): a whole
    decimal integer without ``.``, ``e`` or ``E`` that fits int64 is an ``int``; else a whole
    double (``"4.5"``, ``"1e3"``, ``"inf"``, an integer beyond int64) is a ``float``; other
    text (``"1;2"``, ``"true"``, ``" 1"``) is no number: None.

    Raises:
        ValueError: the whole text is a number but beyond the range of a double
            (``"1e400"``, a 5,000-digit integer). BT.CPP keeps such text as a string.
    """
    if "." not in text and "e" not in text and "E" not in text:
        number = parse_int_exact(text)
        if number is not None:
            return number
    m = _DOUBLE_PREFIX.match(text)
    if m is None or m.end() != len(text):
        return None
    value = _double_of(text)
    if value is None:
        shown = text if len(text) <= _SHOWN_DIGITS else f"{text[:20]}...{text[-10:]}"
        raise ValueError(
            f"the number [{shown}] ({len(text)} characters) is beyond the range of a double"
        )
    return value


# -- numbers -> numbers (BT.CPP Any::convert, convertNumber) ---------------------------------


def check_int64(value: int) -> int:
    """``value`` as a plain int when it fits in int64.

    Raises:
        ValueError: "Value outside the int64 range: N".
    """
    if INT64_MIN <= value <= INT64_MAX:
        return int(value)
    raise ValueError(f"Value outside the int64 range: {int_text(value)}")


def to_int64(value: int | float) -> int:
    """A number as an int64: an integral double in range, or an int in range (bool and
    IntEnum give their integer value).

    Raises:
        ValueError: "Invalid floating point to integer conversion" (a fraction, NaN, inf or a
            double beyond int64), or "Value outside the int64 range".
    """
    if isinstance(value, float):
        if -DOUBLE_2_63 <= value < DOUBLE_2_63 and value.is_integer():
            return int(value)
        raise ValueError("Invalid floating point to integer conversion")
    return check_int64(value)


def to_double(value: int | float) -> float:
    """A number as a double; an integer beyond +-(2**53 - 1) does not convert exactly.

    Raises:
        ValueError: "Loss of precision when converting a large integer number to floating
            point:N".
    """
    if isinstance(value, float):
        return float(value)
    if -MAX_EXACT_INT <= value <= MAX_EXACT_INT:
        return float(value)
    raise ValueError(
        "Loss of precision when converting a large integer number to floating point:"
        + int_text(value)
    )


def number_to_bool(value: int | float) -> bool:
    """BT.CPP ``cast<bool>`` of a number: a double that is not negative (non-zero is true,
    NaN too); of the integers only 0 and 1. (bool counts as unsigned, so a negative number is
    refused first.)

    Raises:
        ValueError: a negative number, or an integer other than 0 and 1.
    """
    if value < 0:
        raise ValueError("Value is negative and can't be converted to unsigned")
    if isinstance(value, float):
        return value != 0.0
    if value == 0 or value == 1:
        return bool(value)
    raise ValueError(f"Implicit casting to bool is not allowed (value {int_text(value)})")


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float))


def is_casting_safe(value: object, declared: object) -> bool:
    """BT.CPP ``isCastingSafe``: the number ``value`` fits the numeric type ``declared``
    exactly (2.0 fits ``int``, 2.5 does not; 2**60 fits ``float`` only if the double holds it
    exactly)."""
    if declared is int:
        if isinstance(value, int):
            return INT64_MIN <= value <= INT64_MAX
        if isinstance(value, float):
            return -DOUBLE_2_63 <= value < DOUBLE_2_63 and value.is_integer()
        return False
    if declared is float:
        if isinstance(value, float):
            return True
        if isinstance(value, int):
            try:
                return int(float(value)) == value
            except OverflowError:
                return False
    return False


def _int_like(number: int, like: object) -> object:
    """``number`` in the Python type of ``like`` (int, bool or an IntEnum)."""
    if isinstance(like, bool):
        if number == 0 or number == 1:
            return bool(number)
        raise ValueError("Implicit casting to bool is not allowed")
    if isinstance(like, IntEnum):
        return type(like)(number)
    return int(number)


def copy_into(value: object, current: object) -> object:
    """The value to store when ``value`` is written over ``current`` (BT.CPP ``Any::copyInto``).

    An empty destination (:data:`aiobt.blackboard.EMPTY`) takes ``value`` as it is; the
    same kind overwrites (keeping the Python type of an int-like destination); numbers
    convert to the destination's kind with checks (2.0 into an int gives 2, 2.5 fails; an
    integer beyond 2**53 into a float fails).

    Raises:
        ValueError: the kinds differ, or a numeric conversion is not exact.
    """
    if current is EMPTY:
        return value
    if _is_number(current) and _is_number(value):
        if isinstance(current, float):
            return to_double(value)  # type: ignore[arg-type]
        number = to_int64(value)  # type: ignore[arg-type]
        return number if type(number) is type(current) else _int_like(number, current)
    if isinstance(current, str) and isinstance(value, str):
        return value
    if type(current) is type(value):
        return value
    raise ValueError("Any::copyInto fails")


def _type_name(target: object) -> str:
    if isinstance(target, type) and typing.get_origin(target) is None:
        return target.__name__
    return str(target)


def _value_type(value: object) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int) and not isinstance(value, Enum):
        return "int"
    return type(value).__name__


def cast_value(value: object, target: Any) -> object:
    """``value`` (a blackboard value that is not a string) as the port type ``target``
    (BT.CPP ``Any::tryCast<T>``), with the checks of the functions above.

    Numbers convert between ``int``, ``float``, ``bool`` and ``IntEnum`` types exactly or not
    at all; numbers become strings with :func:`number_to_string`. A value of another type is
    refused for those targets and passed through as it is for other targets (user classes,
    lists): a port of a user type receives what was stored.

    Raises:
        ValueError: the conversion is not exact, or there is none.
    """
    kind = type(value)
    # The common case first: the entry holds the port's type.
    if kind is target and (kind is not int or INT64_MIN <= value <= INT64_MAX):  # type: ignore[operator]
        return value
    origin: Any = target
    if type(target) is GenericAlias or not isinstance(target, type):
        origin = typing.get_origin(target)  # list[int] (a type on Python 3.10), typing forms
        if not isinstance(origin, type):
            return value
    if isinstance(value, origin) and not (origin is int and isinstance(value, bool)):
        if origin is int:
            return check_int64(value)
        return value
    if _is_number(value):
        number: Any = value
        if origin is float:
            return to_double(number)
        if origin is int:
            return to_int64(number)
        if origin is bool:
            return number_to_bool(number)
        if issubclass(origin, IntEnum):
            return origin(to_int64(number))
        if origin is str:
            return number_to_string(number)
    if origin in (int, float, bool, str) or issubclass(origin, IntEnum):
        raise ValueError(
            f"[Any::convert]: no known safe conversion between [{_value_type(value)}] and "
            f"[{_type_name(target)}]"
        )
    return value


def _to_int(text: str) -> int:
    value = parse_int_prefix(text)
    if value is None:
        raise ValueError(f"Can't convert string [{text}] to integer")
    return value


def _to_float(text: str) -> float:
    value = parse_double_prefix(text)
    if value is None:
        raise ValueError(f"Can't convert string [{text}] to double")
    return value


def _to_bool(text: str) -> bool:
    if text in _TRUE_TEXTS:
        return True
    if text in _FALSE_TEXTS:
        return False
    raise ValueError(f"convertFromString(): invalid bool conversion [{text}]")


def _to_str(text: str) -> str:
    return text


def _to_node_status(text: str) -> NodeStatus:
    try:
        return _NODE_STATUS_NAMES[text]
    except KeyError:
        raise ValueError(f"Cannot convert this to NodeStatus: {text}") from None


def _to_enum(text: str, target: type[IntEnum], enums: Mapping[str, int] | None) -> IntEnum:
    member = target.__members__.get(text)
    if member is not None:
        return member
    number: int | None = None
    if enums is not None and text in enums:
        number = int(enums[text])
    else:
        number = parse_int_exact(text)
    if number is not None:
        try:
            return target(number)
        except ValueError:
            pass
    raise ValueError(f"Can't convert string [{text}] to {target.__name__}")


def _json_item(item: object, element: object) -> object:
    """One item of a ``json:[...]`` list as ``element``, or ``_BAD_ITEM``."""
    if element is bool:
        return item if isinstance(item, bool) else _BAD_ITEM
    if element is str:
        return item if isinstance(item, str) else _BAD_ITEM
    if isinstance(item, bool) or not isinstance(item, (int, float)):
        return _BAD_ITEM
    if element is int and not isinstance(item, int):
        return _BAD_ITEM  # 2.0 is no int here
    try:
        return to_double(item) if element is float else to_int64(item)
    except ValueError:
        return _BAD_ITEM


_BAD_ITEM: Final = object()


def _to_list(text: str, element: object) -> list[object]:
    if text.startswith("json:"):
        try:
            data = json.loads(text[5:])
        except ValueError as exc:  # JSONDecodeError, or an integer beyond Python's limit
            raise ValueError(f"Can't convert string [{text}] to a list: {exc}") from None
        items = [_json_item(x, element) for x in data] if isinstance(data, list) else None
        if items is None or any(x is _BAD_ITEM for x in items):
            raise ValueError(f"Can't convert string [{text}] to list[{_type_name(element)}]")
        return items
    convert = _SIMPLE[element]
    if not text:
        return []
    parts = text.split(";")
    if parts[-1] == "":
        parts.pop()  # a trailing ';' adds nothing (BT.CPP splitString)
    return [convert(part) for part in parts]


_SIMPLE: Final[dict[object, Callable[[str], object]]] = {
    int: _to_int,
    float: _to_float,
    bool: _to_bool,
    str: _to_str,
    NodeStatus: _to_node_status,
}


def _list_element(target: object) -> object | None:
    if typing.get_origin(target) is list:
        args = typing.get_args(target)
        if len(args) == 1 and args[0] in (int, float, bool, str):
            element: object = args[0]
            return element
    return None


def register_converter(target: object, converter: Callable[[str], object]) -> None:
    """Teach aiobt to read ports of type ``target`` from text (BT.CPP's
    ``convertFromString<T>`` specialisation).

    With it, a port ``input_port("goal", Pose)`` accepts a literal in the XML
    (``goal="1.5;2.0"``, converted once when the tree is created: a bad literal is a load
    error naming the file, line, node and port) and a string entry of the blackboard
    (converted when read). Without it such a literal is refused when the tree is loaded.

    Example::

        def parse_pose(text: str) -> Pose:
            x, y = text.split(";")  # a ValueError (or any Exception) means "bad text"
            return Pose(float(x), float(y))

        aiobt.register_converter(Pose, parse_pose)

    Args:
        target: the port type (a class, or a typing form such as ``list[Pose]``).
        converter: ``converter(text) -> value``. Any ``Exception`` it raises is reported
            as a ``ValueError`` "Can't convert string [text] to Pose: ..."; register it
            before creating the trees that use it. A later registration replaces it.
    """
    name = _type_name(target)

    def convert(text: str) -> object:
        try:
            return converter(text)
        except Exception as exc:
            raise ValueError(f"Can't convert string [{text}] to {name}: {exc}") from exc

    _custom_converters[target] = convert
    global _converters_generation
    _converters_generation += 1


#: Counts register_converter() calls: what a literal converts to may have changed since.
_converters_generation = 0


def converters_generation() -> int:
    """A number that changes with every :func:`register_converter` (tree plans made before
    are then made again: their literals were converted with the converters of the time)."""
    return _converters_generation


def converter_for(
    target: object, enums: Mapping[str, int] | None = None
) -> Callable[[str], object] | None:
    """The ``str -> value`` converter of ``target``, or None when the type has none.

    Args:
        target: ``int``, ``float``, ``bool``, ``str``, ``NodeStatus``, an ``IntEnum``
            subclass, ``list[int]``/``list[float]``/``list[str]``/``list[bool]``, or a type
            given to :func:`register_converter`. ``None`` and other types have no converter.
        enums: scripting enums (name -> value) honoured by enum targets.
    """
    if target is None:
        return None
    custom = _custom_converters.get(target)
    if custom is not None:
        return custom
    simple = _SIMPLE.get(target)
    if simple is not None:
        return simple
    if isinstance(target, type) and issubclass(target, IntEnum):
        enum_type = target

        def convert_enum(text: str) -> object:
            return _to_enum(text, enum_type, enums)

        return convert_enum
    element = _list_element(target)
    if element is not None:

        def convert_list(text: str) -> object:
            return _to_list(text, element)

        return convert_list
    return None


def convert_from_string(
    text: str, target: object, enums: Mapping[str, int] | None = None
) -> object:
    """Convert ``text`` to ``target`` with BT.CPP's rules (spec §4.10).

    * ``int``: the longest decimal prefix (``"42abc"`` -> 42, ``"4.5"`` -> 4,
      ``"0x10"`` -> 0); no leading space or '+'; int64 range.
    * ``float``: the longest numeric prefix (``"1e3"``, ``".5"``, ``"inf"``, ``"1,5"`` -> 1.0).
    * ``bool``: exactly ``0 1 true false True False TRUE FALSE``.
    * ``str``: the text itself. ``NodeStatus``: a status name.
    * ``IntEnum`` subclasses: a member name, else a scripting enum of ``enums``, else a whole
      integer, which must be a member.
    * ``list[int]`` etc.: ``;``-separated items (a trailing ``;`` adds nothing, ``""`` is
      ``[]``), or ``json:[...]``.

    Raises:
        ValueError: the text does not convert, or ``target`` has no converter.
    """
    convert = converter_for(target, enums)
    if convert is None:
        raise ValueError(f"No string converter for type [{_type_name(target)}]")
    return convert(text)


def number_to_string(value: float) -> str:
    """A number as text: ints in decimal; integral floats without a fraction (``"3"``),
    other floats as Python's shortest repr (``"1.5"``), ``"inf"``, ``"-inf"``, ``"nan"``.

    Differs from BT.CPP, which prints doubles with ``%f`` (``"3.000000"``).
    """
    if isinstance(value, int):
        return str(int(value))  # bool and IntEnum print as their integer value
    if value != value:
        return "nan"
    if value in (math.inf, -math.inf):
        return "inf" if value > 0 else "-inf"
    if value.is_integer():
        return str(int(value))
    return repr(float(value))
