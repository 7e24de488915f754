"""Strings to typed values and numbers to strings (BT.CPP src/basic_types.cpp convertFromString).

Python types stand for the C++ types of BT.CPP: ``int`` is int64, ``float`` is double, ``str``
is std::string, ``bool`` is bool, an ``IntEnum`` subclass is a C++ enum, ``list[int]`` etc. are
``std::vector<...>``. Every converter raises a plain ``ValueError`` whose message follows
BT.CPP's ("Can't convert string [S] to integer"); callers wrap it in their own error.
"""

from __future__ import annotations

__all__ = (
    "INT64_MAX",
    "INT64_MIN",
    "MAX_EXACT_INT",
    "convert_from_string",
    "converter_for",
    "number_to_string",
    "parse_double_prefix",
    "parse_int_prefix",
    "register_converter",
)

import json
import math
import re
import typing
from collections.abc import Callable, Mapping
from enum import IntEnum
from typing import Final

from aiobt.status import NodeStatus

INT64_MIN: Final = -(2**63)
INT64_MAX: Final = 2**63 - 1
#: The largest integer a double holds exactly everywhere below it (2**53 - 1); BT.CPP refuses
#: to convert a larger integer to double ("Loss of precision ...").
MAX_EXACT_INT: Final = 2**53 - 1

# std::from_chars(int64): an optional '-', then decimal digits; the longest prefix counts.
_INT_PREFIX: Final = re.compile(r"-?[0-9]+")
_INT_FULL: Final = re.compile(r"-?[0-9]+\Z")
# std::from_chars(double, chars_format::general) in the C locale: decimal mantissa with an
# optional well-formed exponent, or inf / infinity / nan / nan(chars), case-insensitive.
_DOUBLE_PREFIX: Final = re.compile(
    r"-?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
    r"|(?i:infinity|inf|nan(?:\([0-9A-Za-z_]*\))?))"
)
_NONZERO_DIGIT: Final = re.compile(r"[1-9]")

_TRUE_TEXTS: Final = frozenset({"1", "true", "True", "TRUE"})
_FALSE_TEXTS: Final = frozenset({"0", "false", "False", "FALSE"})
_NODE_STATUS_NAMES: Final = {s.name: s for s in NodeStatus}

_custom_converters: dict[object, Callable[[str], object]] = {}


def parse_int_prefix(text: str) -> int | None:
    """The int64 value of the longest decimal prefix of ``text``, like ``std::from_chars``.

    Returns None when there is no prefix or the value does not fit in int64.
    """
    m = _INT_PREFIX.match(text)
    if m is None:
        return None
    value = int(m.group())
    if value < INT64_MIN or value > INT64_MAX:
        return None
    return value


def parse_double_prefix(text: str) -> float | None:
    """The double value of the longest numeric prefix of ``text``, like ``std::from_chars``.

    No leading space, no '+', no hex; ``"1,5"`` gives 1.0. Returns None when there is no
    prefix or the value is out of the double range (overflow, or underflow to zero).
    """
    m = _DOUBLE_PREFIX.match(text)
    if m is None:
        return None
    s = m.group()
    body = s.lstrip("-").lower()
    if body.startswith("nan"):
        return -math.nan if s.startswith("-") else math.nan
    value = float("-inf" if s.startswith("-") else "inf") if body.startswith("inf") else float(s)
    if math.isinf(value) and not body.startswith("inf"):
        return None  # overflow: from_chars reports result_out_of_range
    if value == 0.0 and _NONZERO_DIGIT.search(s.split("e")[0].split("E")[0]):
        return None  # underflow to zero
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
    elif _INT_FULL.match(text):
        number = int(text)
    if number is not None:
        try:
            return target(number)
        except ValueError:
            pass
    raise ValueError(f"Can't convert string [{text}] to {target.__name__}")


def _element_ok(item: object, element: object) -> bool:
    if element is bool:
        return isinstance(item, bool)
    if element is int:
        return isinstance(item, int) and not isinstance(item, bool)
    if element is float:
        return isinstance(item, (int, float)) and not isinstance(item, bool)
    return isinstance(item, str)


def _to_list(text: str, element: object) -> list[object]:
    if text.startswith("json:"):
        try:
            data = json.loads(text[5:])
        except json.JSONDecodeError as exc:
            raise ValueError(f"Can't convert string [{text}] to a list: {exc}") from None
        if not isinstance(data, list) or not all(_element_ok(x, element) for x in data):
            raise ValueError(f"Can't convert string [{text}] to list[{_type_name(element)}]")
        return [float(x) for x in data] if element is float else data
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


def _type_name(target: object) -> str:
    if isinstance(target, type) and typing.get_origin(target) is None:
        return target.__name__
    return str(target)


def _list_element(target: object) -> object | None:
    if typing.get_origin(target) is list:
        args = typing.get_args(target)
        if len(args) == 1 and args[0] in (int, float, bool, str):
            element: object = args[0]
            return element
    return None


def register_converter(target: object, converter: Callable[[str], object]) -> None:
    """Teach :func:`convert_from_string` a new target type (BT.CPP's convertFromString<T>
    specialisation). ``converter(text)`` must raise ``ValueError`` on bad text."""
    _custom_converters[target] = converter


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
