"""Diagnostic: one problem found in a tree file, located by file, line and column, and its
text, JSON and GitHub-annotation forms (what ``aiobt validate`` and ``aiobt lint`` print)."""

from __future__ import annotations

__all__ = ("Diagnostic", "Severity", "format_github", "format_json", "format_text")

import json
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Literal

Severity = Literal["error", "warning"]

#: Source lines longer than this are shown as a window around the column.
_MAX_SHOWN: int = 200


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem in a file.

    Attributes:
        filename: the file, as given on the command line (or as an ``<include>`` named it).
        line: 1-based line, or ``None`` when the problem has no place in the file.
        column: 1-based column (characters, not bytes), or ``None``.
        severity: ``"error"`` (the file does not load) or ``"warning"`` (it loads, but is
            likely wrong).
        code: a short stable name of the check, e.g. ``unknown-node`` or ``unwritten-key``.
        message: what is wrong, on one line.
        source: the text of the offending line (without its newline), or ``None``.
    """

    filename: str
    line: int | None
    column: int | None
    severity: Severity
    code: str
    message: str
    source: str | None = None

    @property
    def sort_key(self) -> tuple[str, int, int, str]:
        return (self.filename, self.line or 0, self.column or 0, self.message)


def _excerpt(diagnostic: Diagnostic) -> str:
    text = diagnostic.source
    if text is None or not text.strip():
        return ""
    col = (diagnostic.column or 1) - 1
    if len(text) > _MAX_SHOWN:
        start = max(0, col - _MAX_SHOWN // 2)
        text = text[start : start + _MAX_SHOWN]
        col -= start
    # Tabs keep their width under the caret: the caret line copies them.
    pad = "".join(c if c == "\t" else " " for c in text[:col])
    caret = f"\n    {pad}^" if diagnostic.column is not None else ""
    return f"\n    {text}{caret}"


def format_text(diagnostic: Diagnostic) -> str:
    """``File "t.xml", line 3, column 9: error [unknown-node]: ...`` then the line and a caret,
    the form of the loader's own messages."""
    where = [f'File "{diagnostic.filename}"']
    if diagnostic.line is not None:
        where.append(f"line {diagnostic.line}")
    if diagnostic.column is not None:
        where.append(f"column {diagnostic.column}")
    head = f"{', '.join(where)}: {diagnostic.severity} [{diagnostic.code}]: {diagnostic.message}"
    return head + _excerpt(diagnostic)


def format_json(diagnostics: Iterable[Diagnostic]) -> str:
    """A JSON array of objects with the fields of :class:`Diagnostic`."""
    return json.dumps([asdict(d) for d in diagnostics], indent=2, ensure_ascii=False)


def _escape_github(text: str, *, property_value: bool = False) -> str:
    text = text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
    if property_value:
        text = text.replace(":", "%3A").replace(",", "%2C")
    return text


def format_github(diagnostic: Diagnostic) -> str:
    """A GitHub Actions workflow command: ``::error file=t.xml,line=3,col=9::message``."""
    props = [f"file={_escape_github(diagnostic.filename, property_value=True)}"]
    if diagnostic.line is not None:
        props.append(f"line={diagnostic.line}")
    if diagnostic.column is not None:
        props.append(f"col={diagnostic.column}")
    props.append(f"title={_escape_github(diagnostic.code, property_value=True)}")
    return f"::{diagnostic.severity} {','.join(props)}::{_escape_github(diagnostic.message)}"
