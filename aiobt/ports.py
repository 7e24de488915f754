"""Port declarations and the forms a port value takes in XML (BT.CPP basic_types.h, PortInfo)."""

from __future__ import annotations

__all__ = (
    "NO_DEFAULT",
    "PortDirection",
    "PortInfo",
    "PortsList",
    "bidirectional_port",
    "blackboard_key",
    "input_port",
    "is_blackboard_pointer",
    "is_valid_port_name",
    "output_port",
    "validate_port_name",
)

from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any, Final

from .errors import RegistrationError


class _NoDefault:
    """The type of ``NO_DEFAULT``: a port without a default value."""

    _instance: _NoDefault | None = None

    def __new__(cls) -> _NoDefault:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "NO_DEFAULT"

    def __bool__(self) -> bool:
        return False


#: Marks a port that has no default value.
NO_DEFAULT: Final = _NoDefault()

#: Attribute names a port may not take: they mean something else on every node.
RESERVED_NAMES: Final = frozenset(
    {
        "name",
        "ID",
        "_autoremap",
        "_failureIf",
        "_successIf",
        "_skipIf",
        "_while",
        "_onHalted",
        "_onFailure",
        "_onSuccess",
        "_post",
    }
)
_FORBIDDEN_CHARS: Final = frozenset(" \t\r\n<>&\"'/\\:*?|.")


class PortDirection(Enum):
    """Which way data flows through a port."""

    INPUT = "Input"
    OUTPUT = "Output"
    INOUT = "InOut"


@dataclass(frozen=True, slots=True)
class PortInfo:
    """A declared port: its name, direction, Python type (``None`` = any), default, description.

    ``type_name`` is the C++ type name written in the node models (``writeTreeNodesModelXML``,
    Groot2's palette) when the Python type does not say it, e.g. ``"unsigned int"``; ``None``
    derives it from ``type`` (see ``aiobt.xml.writer.cpp_type_name``).
    """

    name: str
    direction: PortDirection
    type: Any = None
    default: object = NO_DEFAULT
    description: str = ""
    type_name: str | None = None

    @property
    def has_default(self) -> bool:
        return self.default is not NO_DEFAULT


PortsList = Sequence[PortInfo]


def is_valid_port_name(name: str) -> bool:
    """BT.CPP's rule: an ASCII letter first, no forbidden characters, not a reserved name."""
    if not name or name in RESERVED_NAMES:
        return False
    first = name[0]
    if not (first.isascii() and first.isalpha()):
        return False
    return not any(c in _FORBIDDEN_CHARS or ord(c) < 32 for c in name)


def validate_port_name(name: str) -> None:
    """Raise ``RegistrationError`` unless ``name`` may be used as a port name."""
    if not is_valid_port_name(name):
        raise RegistrationError(
            f"invalid port name {name!r}: the name of a port must not be `name` or `ID`, "
            "must start with an alphabetic character, and must not contain spaces or any of "
            "< > & \" ' / \\ : * ? | . (a leading underscore is reserved)"
        )


def _make(
    direction: PortDirection,
    name: str,
    type_: Any,
    default: object,
    description: str,
    type_name: str | None,
) -> PortInfo:
    validate_port_name(name)
    if (
        direction is PortDirection.OUTPUT
        and default is not NO_DEFAULT
        and not (isinstance(default, str) and is_blackboard_pointer(default))
    ):
        raise RegistrationError(
            f"output port {name!r}: the default can only refer to a blackboard entry, "
            f"i.e. use the syntax '{{key}}' (got {default!r})"
        )
    return PortInfo(name, direction, type_, default, description, type_name)


def input_port(
    name: str,
    type: Any = None,
    default: object = NO_DEFAULT,
    description: str = "",
    *,
    type_name: str | None = None,
) -> PortInfo:
    """Declare an input port. ``default`` may be a value, a string to convert, ``"{key}"``
    or ``"{=}"`` (the entry named like the port)."""
    return _make(PortDirection.INPUT, name, type, default, description, type_name)


def output_port(
    name: str,
    type: Any = None,
    default: object = NO_DEFAULT,
    description: str = "",
    *,
    type_name: str | None = None,
) -> PortInfo:
    """Declare an output port; its default, if any, must be ``"{key}"`` or ``"{=}"``."""
    return _make(PortDirection.OUTPUT, name, type, default, description, type_name)


def bidirectional_port(
    name: str,
    type: Any = None,
    default: object = NO_DEFAULT,
    description: str = "",
    *,
    type_name: str | None = None,
) -> PortInfo:
    """Declare a port that is read and written."""
    return _make(PortDirection.INOUT, name, type, default, description, type_name)


def is_blackboard_pointer(text: str) -> bool:
    """``{key}`` after trimming spaces, at least one character between the braces."""
    stripped = text.strip(" ")
    return len(stripped) >= 3 and stripped[0] == "{" and stripped[-1] == "}"


def blackboard_key(port_name: str, text: str) -> str | None:
    """The entry a port value refers to, or ``None`` for a literal.

    ``{=}`` and a bare ``=`` mean the entry named like the port; ``{key}`` keeps the text
    between the braces verbatim (``{ x }`` is the key ``" x "``, as in BT.CPP).
    """
    if text == "=" or text.strip(" ") == "{=}":
        return port_name
    if is_blackboard_pointer(text):
        return text.strip(" ")[1:-1]
    return None
