"""The loggers' file handling: every I/O error becomes a ``LoggerError`` naming the file."""

from __future__ import annotations

__all__ = ("BUFFER_SIZE", "open_binary", "open_text", "writing")

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO, Final, TextIO

from ..errors import LoggerError

#: Writes reach the file when this much is buffered (or on flush / close).
BUFFER_SIZE: Final = 1 << 16


def _open(path: str | Path, what: str, mode: str, **options: Any) -> Any:
    try:
        return open(path, mode, buffering=BUFFER_SIZE, **options)
    except OSError as exc:
        raise LoggerError(f"{what}: cannot create '{path}': {exc.strerror or exc}") from None


def open_binary(path: str | Path, what: str) -> BinaryIO:
    """``path`` created (or truncated) for buffered binary writes.

    Raises:
        LoggerError: the file cannot be created (``what: cannot create 'path': reason``).
    """
    stream: BinaryIO = _open(path, what, "wb")
    return stream


def open_text(path: str | Path, what: str) -> TextIO:
    """``path`` created (or truncated) for buffered UTF-8 text writes.

    Raises:
        LoggerError: the file cannot be created (``what: cannot create 'path': reason``).
    """
    stream: TextIO = _open(path, what, "w", encoding="utf-8")
    return stream


@contextmanager
def writing(what: str, name: object) -> Iterator[None]:
    """Turn the I/O errors of the block into ``LoggerError`` (``what: cannot write 'name'``)."""
    try:
        yield
    except (OSError, ValueError) as exc:
        raise LoggerError(f"{what}: cannot write '{name}': {exc}") from None
