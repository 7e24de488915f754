"""Columns for the model's line numbers: where a node element, one of its attributes, or a
character inside an attribute's value starts in the file.

The reader keeps only the line of each element (lxml knows no columns), which is enough for
the loader's messages; a caret needs the column, so it is found here again in the text.
"""

from __future__ import annotations

__all__ = ("Position", "SourceIndex")

import bisect
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..xml.model import Document, NodeElement

#: Reading a file again for its columns: beyond this size the caret is left out.
_MAX_BYTES = 32 * 1024 * 1024


@dataclass(frozen=True, slots=True)
class Position:
    """A 1-based line and column, and the text of that line."""

    line: int
    column: int | None
    source: str | None


class _Text:
    """One file's text with its line offsets."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def line(self, number: int) -> str | None:
        if not 1 <= number <= len(self.starts):
            return None
        start = self.starts[number - 1]
        end = self.text.find("\n", start)
        return self.text[start : end if end >= 0 else len(self.text)].rstrip("\r")

    def position(self, offset: int) -> tuple[int, int]:
        index = bisect.bisect_right(self.starts, offset) - 1
        return index + 1, offset - self.starts[index] + 1

    def line_start(self, number: int) -> int | None:
        return self.starts[number - 1] if 1 <= number <= len(self.starts) else None


def _tag_end(text: str, start: int) -> int:
    """The offset just past the ``>`` that closes the start tag opened at ``start``."""
    quote = ""
    for index in range(start, len(text)):
        char = text[index]
        if quote:
            if char == quote:
                quote = ""
        elif char in "\"'":
            quote = char
        elif char == ">":
            return index + 1
    return len(text)


def _raw_offset(raw: str, start: int, decoded: int) -> int:
    """The offset in the file of the ``decoded``-th character of the value starting at
    ``start`` (an entity such as ``&lt;`` is one character of the value)."""
    position = start
    for _ in range(decoded):
        if position >= len(raw):
            break
        if raw[position] == "&":
            end = raw.find(";", position)
            position = end + 1 if end >= 0 else position + 1
        else:
            position += 1
    return position


class SourceIndex:
    """Finds columns in the files a document was read from."""

    def __init__(self) -> None:
        self._texts: dict[str, _Text | None] = {}
        # Which of the same-tag elements on its line each element is (0 = the first).
        self._occurrence: dict[int, int] = {}

    def add_document(self, document: Document) -> None:
        """Number the elements sharing a line and a tag, so each finds its own start tag."""
        counts: dict[tuple[str | None, int, str], int] = {}
        for definition in document.trees:
            for element in definition.root.iter_nodes():
                key = (element.filename, element.line, element.tag)
                self._occurrence[id(element)] = counts.get(key, 0)
                counts[key] = counts.get(key, 0) + 1

    def _text(self, filename: str) -> _Text | None:
        if filename not in self._texts:
            try:
                path = Path(filename)
                data = path.read_bytes() if path.stat().st_size <= _MAX_BYTES else None
            except OSError:
                data = None
            if data is None:
                self._texts[filename] = None
            else:
                self._texts[filename] = _Text(data.decode("utf-8-sig", errors="replace"))
        return self._texts[filename]

    def line(self, filename: str, line: int | None, column: int | None = None) -> Position:
        """The position as given, with the text of its line."""
        text = self._text(filename)
        source = text.line(line) if text is not None and line is not None else None
        return Position(line or 0, column, source)

    def _tag_start(self, text: _Text, tag: str, line: int, occurrence: int) -> int | None:
        start = text.line_start(line)
        if start is None:
            return None
        end = text.starts[line] if line < len(text.starts) else len(text.text)
        pattern = re.compile("<" + re.escape(tag) + r"(?=[\s/>]|$)")
        found = [m.start() for m in pattern.finditer(text.text, start, end)]
        if not found:
            return None
        return found[min(occurrence, len(found) - 1)]

    def tag(self, filename: str | None, line: int, tag: str, occurrence: int = 0) -> Position:
        """Where ``<tag`` starts on ``line`` (the ``occurrence``-th one there)."""
        text = self._text(filename) if filename is not None else None
        if text is None:
            return Position(line, None, None)
        offset = self._tag_start(text, tag, line, occurrence)
        column = None if offset is None else text.position(offset)[1]
        return Position(line, column, text.line(line))

    def element(self, element: NodeElement) -> Position:
        """Where the element's start tag begins."""
        return self.tag(
            element.filename, element.line, element.tag, self._occurrence.get(id(element), 0)
        )

    def attribute(
        self, element: NodeElement, attribute: str, value_offset: int | None = None
    ) -> Position:
        """Where ``attribute`` starts in the element's start tag, or, with ``value_offset``,
        where that character of its value is."""
        text = self._text(element.filename) if element.filename is not None else None
        if text is None:
            return Position(element.line, None, None)
        start = self._tag_start(
            text, element.tag, element.line, self._occurrence.get(id(element), 0)
        )
        if start is None:
            return self.element(element)
        end = _tag_end(text.text, start)
        pattern = re.compile(r"(?<![\w:.-])" + re.escape(attribute) + r"\s*=\s*([\"'])")
        match = pattern.search(text.text, start, end)
        if match is None:
            return self.element(element)
        offset = match.start()
        if value_offset is not None:
            offset = _raw_offset(text.text, match.end(), value_offset)
        line, column = text.position(offset)
        return Position(line, column, text.line(line))

    def first_attribute_named(
        self, element: NodeElement, names: Iterable[str], message: str
    ) -> Position:
        """The attribute of ``element`` that ``message`` names (``[port]``, ``"port"`` or
        ``port="``), or the element itself when it names none."""
        message = message.replace(element.describe(), "")  # its own name="..." is no port
        for name in names:
            if f"[{name}]" in message or f'"{name}"' in message or f'{name}="' in message:
                return self.attribute(element, name)
        return self.element(element)
