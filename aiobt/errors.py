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
        ├── ScriptError               run-time script error (unknown variable, bad operand type),
        │                             with the node, attribute, file, line and a caret once located
        ├── BlackboardError           (also a KeyError) missing or empty entry, type lock violated
        ├── HaltTimeoutError          a halted task did not finish within the tree's halt timeout
        ├── ActionCancelledError      an action's task was cancelled, and not by the tree
        └── TreeStateError            lifecycle misuse: ticking outside ``async with tree``

    LoadWarning (a UserWarning)       accepted, but probably not what was meant: file and line
"""

from __future__ import annotations

__all__ = (
    "ActionCancelledError",
    "BehaviorTreeError",
    "BlackboardError",
    "ExecutionError",
    "HaltTimeoutError",
    "JSONConversionError",
    "LoadWarning",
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


def _location(filename: str | None, line: int | None, column: int | None = None) -> str:
    """``File "t.xml", line 3, column 7``, each part only when known ("" when none is)."""
    where: list[str] = []
    if filename is not None:
        where.append(f'File "{filename}"')
    if line is not None:
        where.append(f"line {line}")
    if column is not None:
        where.append(f"column {column}")
    return ", ".join(where)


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
        where = _location(self.filename, self.line, self.column)
        return f"{where}: {self.message}" if where else self.message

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


def _script_excerpt(script: str, line: int, column: int | None) -> str:
    """The script line *line* (at most 200 characters) and, when the column is known, a caret
    under it: what script errors show after their message."""
    lines = script.split("\n")
    src = lines[line - 1] if 1 <= line <= len(lines) else ""
    if column is None:
        shown = src if len(src) <= 200 else src[:200]
        return f"\n    {shown}"
    start = 0 if len(src) <= 200 else max(0, column - 1 - 100)
    return f"\n    {src[start : start + 200]}\n    {' ' * (column - 1 - start)}^"


def _line_and_column(script: str, pos: int) -> tuple[int, int]:
    """The 1-based line and column of offset *pos* in *script*."""
    before = script[:pos]
    return before.count("\n") + 1, pos - (before.rfind("\n") + 1) + 1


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
        self.line, self.column = _line_and_column(script, self.pos)
        super().__init__(self._format())

    def _format(self) -> str:
        prefix = f"{self.where}: " if self.where else ""
        return (
            f"{prefix}{self.detail} (at line {self.line}, column {self.column})"
            f"{_script_excerpt(self.script, self.line, self.column)}"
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
    """A script failed while running: unknown variable, bad operand type, bad assignment.

    Raised with BT.CPP's message alone; the node that owns the script then locates it
    (:meth:`locate`), and from then on the message starts with where the script is written
    (file, line, element and attribute, as load errors do) and ends with the script line and a
    caret under the operator or name that failed.

    Attributes:
        detail: the message without the location (BT.CPP's words).
        where: ``File "t.xml", line 3, <Open name="o"> _skipIf="door"``, or ``None``.
        script: the script text, or ``None`` before it is located.
        line, column: 1-based position of the failing operator or name in the script
            (``None`` when unknown; ``column`` is unknown on Python 3.10, which does not
            record columns in its code objects).
    """

    def __init__(
        self,
        detail: str,
        *,
        where: str | None = None,
        script: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.detail = detail
        self.where = where
        self.script = script
        self.line = line
        self.column = column
        super().__init__(detail)

    def locate(
        self, where: str | None, script: str | None, line: int | None, column: int | None
    ) -> None:
        """Record where the failing script is written and where in it the error happened."""
        self.where = where
        self.script = script
        self.line = line
        self.column = column

    def __str__(self) -> str:
        if self.where is None and self.line is None:
            return self.detail
        text = f"{self.where}: {self.detail}" if self.where else self.detail
        if self.script is None or self.line is None:
            return text
        at = f"line {self.line}" + (f", column {self.column}" if self.column is not None else "")
        return f"{text} (at {at}){_script_excerpt(self.script, self.line, self.column)}"

    def __reduce__(self) -> tuple[object, ...]:
        return (
            _rebuild_script_error,
            (type(self), self.detail, self.where, self.script, self.line, self.column),
        )


def _rebuild_script_error(
    cls: type[ScriptError],
    detail: str,
    where: str | None,
    script: str | None,
    line: int | None,
    column: int | None,
) -> ScriptError:
    return cls(detail, where=where, script=script, line=line, column=column)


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


class ActionCancelledError(ExecutionError):
    """A coroutine action's task was cancelled by something other than the tree (asyncio's
    ``task.cancel()`` on it, a ``CancelledError`` it raised or let through from a future
    cancelled elsewhere) while the tree itself was not: the action has no result, so its
    node cannot finish, and the tree raises this instead of waiting for ever."""


class TreeStateError(ExecutionError):
    """The tree was used in a state that does not allow it (e.g. ticking outside its scope)."""


class LoadWarning(UserWarning):
    """A tree file is accepted but something in it is probably not what was meant, or will
    not load in every BehaviorTree.CPP release (a missing ``BTCPP_format``, a tree ID with a
    space...). Issued with :func:`warnings.warn`; the message starts with the file and line.

    Attributes:
        message: the remark without the location.
        filename: the file (``None`` for text read without a name).
        line: the 1-based line (``None`` when unknown).
    """

    def __init__(
        self, message: str, *, filename: str | None = None, line: int | None = None
    ) -> None:
        self.message = message
        self.filename = filename
        self.line = line
        where = _location(filename, line)
        super().__init__(f"{where}: {message}" if where else message)

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild_load_warning, (self.message, self.filename, self.line))


def _rebuild_load_warning(message: str, filename: str | None, line: int | None) -> LoadWarning:
    return LoadWarning(message, filename=filename, line=line)
