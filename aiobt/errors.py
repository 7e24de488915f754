"""Every exception aiobt raises on purpose.

The split follows BT.CPP's exceptions.h: a ``LogicError`` means the tree, the XML or a
registration is wrong and is raised when the tree is loaded or created; an ``ExecutionError``
happened while ticking::

    BehaviorTreeError                 everything aiobt raises on purpose
    ├── LoggerError                   a logger cannot use its file (extension, I/O, a corrupt log)
    ├── JSONConversionError           (also a ValueError) a value has no JSON form, or a JSON
    │                                 value no Python one (unknown ``__type``)
    ├── NodeLookupError               (also a KeyError) no node with that path or uid
    ├── LogicError                    the tree or a registration is wrong (load / creation time)
    │   ├── XMLError                  file, line, column: malformed XML, bad <include>, limits
    │   ├── UnknownNodeError          an unregistered ID, with the closest registered IDs
    │   ├── RegistrationError         duplicate ID, reserved or invalid port name
    │   ├── PortError                 undeclared port, bad literal, type clash between ports
    │   └── ScriptSyntaxError         (also a ValueError) script, column, caret line
    └── ExecutionError                happened while ticking
        ├── NodeExecutionError        node_path, registration_id, node_name; ``from`` the original
        ├── ScriptError               run-time script error (unknown variable, bad operand type)
        ├── BlackboardError           (also a KeyError) missing or empty entry, type lock violated
        ├── HaltTimeoutError          a halted task did not finish within the tree's halt timeout
        └── TreeStateError            lifecycle misuse: ticking outside ``async with tree``
"""

from __future__ import annotations

__all__ = (
    "BehaviorTreeError",
    "BlackboardError",
    "ExecutionError",
    "HaltTimeoutError",
    "JSONConversionError",
    "LogicError",
    "LoggerError",
    "NodeExecutionError",
    "NodeLookupError",
    "PortError",
    "RegistrationError",
    "ScriptError",
    "ScriptSyntaxError",
    "TreeStateError",
    "UnknownNodeError",
    "XMLError",
)

from collections.abc import Sequence


class BehaviorTreeError(Exception):
    """Base class of every exception aiobt raises on purpose."""


class LoggerError(BehaviorTreeError):
    """A logger cannot use its file: wrong extension, an I/O error, a corrupt or truncated log.

    The message names the file.
    """


class JSONConversionError(BehaviorTreeError, ValueError):
    """A blackboard value cannot be converted to JSON or back (``aiobt.json_export``).

    Also a ``ValueError``.
    """


class NodeLookupError(BehaviorTreeError, KeyError):
    """No node of the tree has the path or uid asked for. Also a ``KeyError``."""

    def __init__(self, message: str) -> None:
        self.message = message
        super().__init__(message)

    def __str__(self) -> str:  # KeyError would print the repr of the message
        return self.message

    def __reduce__(self) -> tuple[object, ...]:
        return (type(self), (self.message,))


class LogicError(BehaviorTreeError):
    """The tree, the XML or a registration is wrong; raised when loading or creating a tree."""


class XMLError(LogicError):
    """An XML document is malformed or breaks a structural rule.

    The message starts with ``File "path", line L`` when the location is known.
    """

    def __init__(
        self,
        message: str,
        *,
        filename: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column
        super().__init__(self._format())

    def _format(self) -> str:
        where: list[str] = []
        if self.filename is not None:
            where.append(f'File "{self.filename}"')
        if self.line is not None:
            where.append(f"line {self.line}")
        if self.column is not None:
            where.append(f"column {self.column}")
        return f"{', '.join(where)}: {self.message}" if where else self.message

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild_xml_error, (self.message, self.filename, self.line, self.column))


def _rebuild_xml_error(
    message: str, filename: str | None, line: int | None, column: int | None
) -> XMLError:
    return XMLError(message, filename=filename, line=line, column=column)


class UnknownNodeError(XMLError):
    """An XML element names a node ID that is not registered."""

    def __init__(
        self,
        node_id: str,
        suggestions: Sequence[str] = (),
        *,
        filename: str | None = None,
        line: int | None = None,
    ) -> None:
        self.node_id = node_id
        self.suggestions = tuple(suggestions)
        message = f"Node not recognized: {node_id}"
        if self.suggestions:
            message += f" (did you mean {', '.join(repr(s) for s in self.suggestions)}?)"
        super().__init__(message, filename=filename, line=line)

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild_unknown, (self.node_id, self.suggestions, self.filename, self.line))


def _rebuild_unknown(
    node_id: str, suggestions: Sequence[str], filename: str | None, line: int | None
) -> UnknownNodeError:
    return UnknownNodeError(node_id, suggestions, filename=filename, line=line)


class RegistrationError(LogicError):
    """A node registration is invalid: duplicate ID, reserved or malformed port name."""


class PortError(LogicError):
    """A port is undeclared, its literal cannot be converted, or two ports clash on a type."""


class ScriptSyntaxError(LogicError, ValueError):
    """A script does not parse. Also a ``ValueError``.

    Attributes:
        script: the whole script text.
        pos: 0-based offset of the offending token.
        line, column: 1-based position of the offending token.
        detail: what was expected and what was found.
    """

    def __init__(self, detail: str, script: str, pos: int, where: str | None = None) -> None:
        self.detail = detail
        #: Where the script was written, e.g. ``File "t.xml", line 3, <Open _skipIf="...">``.
        self.where = where
        self.script = script
        self.pos = max(0, min(pos, len(script)))
        before = script[: self.pos]
        self.line = before.count("\n") + 1
        self.column = self.pos - (before.rfind("\n") + 1) + 1
        super().__init__(self._format())

    def _format(self) -> str:
        lines = self.script.split("\n")
        src = lines[self.line - 1] if lines else ""
        shown = src if len(src) <= 200 else src[max(0, self.column - 100) : self.column + 100]
        offset = self.column - 1 if len(src) <= 200 else min(self.column - 1, 100)
        prefix = f"{self.where}: " if self.where else ""
        return (
            f"{prefix}{self.detail} (at line {self.line}, column {self.column})\n"
            f"    {shown}\n"
            f"    {' ' * offset}^"
        )

    def located(self, where: str) -> ScriptSyntaxError:
        """The same error, saying where the script was written."""
        return type(self)(self.detail, self.script, self.pos, where)

    def __reduce__(self) -> tuple[object, ...]:
        return (type(self), (self.detail, self.script, self.pos, self.where))


class ExecutionError(BehaviorTreeError):
    """Something went wrong while ticking."""


class NodeExecutionError(ExecutionError, RuntimeError):
    """An exception escaped a node's tick; the original is the ``__cause__``.

    Only the innermost failing node wraps the error, so ``node_path`` names the deepest node.
    """

    def __init__(
        self, node_path: str, registration_id: str, node_name: str, original_message: str
    ) -> None:
        self.node_path = node_path
        self.registration_id = registration_id
        self.node_name = node_name
        self.original_message = original_message
        super().__init__(f"Exception in node '{node_path}' [{registration_id}]: {original_message}")

    def __reduce__(self) -> tuple[object, ...]:
        return (
            type(self),
            (self.node_path, self.registration_id, self.node_name, self.original_message),
        )


class ScriptError(ExecutionError):
    """A script failed while running: unknown variable, bad operand type, bad assignment."""


class BlackboardError(ExecutionError, KeyError):
    """A blackboard entry is missing or empty, or a write breaks its type lock.

    Also a ``KeyError``, so ``except KeyError`` around ``bb.get(key)`` works.
    """

    def __init__(self, message: str, key: str | None = None) -> None:
        self.message = message
        self.key = key
        super().__init__(message)

    def __str__(self) -> str:  # KeyError would print the repr of the message
        return self.message

    def __reduce__(self) -> tuple[object, ...]:
        return (type(self), (self.message, self.key))


class HaltTimeoutError(ExecutionError):
    """A halted action's task did not finish its cleanup within the tree's halt timeout."""


class TreeStateError(ExecutionError):
    """The tree was used in a state that does not allow it (e.g. ticking outside its scope)."""
