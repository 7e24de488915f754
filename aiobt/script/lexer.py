"""The tokenizer of the scripting language (BT.CPP src/script_tokenizer.cpp, 4.10 rules).

Malformed input never raises here: it becomes an ``ERROR`` token, reported by the parser only
if it reaches it (as BT.CPP does). Differs from BT.CPP 4.10: ``"double quoted"`` strings are
accepted like single-quoted ones (4.8 accepted them too).
"""

from __future__ import annotations

__all__ = ("tokenize",)

from typing import Final

from aiobt.script.tokens import Token, TokenKind

_DIGITS: Final = frozenset("0123456789")
_HEX_DIGITS: Final = frozenset("0123456789abcdefABCDEF")
_LETTERS: Final = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ")
_IDENT_START: Final = _LETTERS | {"_", "@"}
_IDENT_CHARS: Final = _LETTERS | _DIGITS | {"_"}
_WHITESPACE: Final = frozenset(" \t\n\r")
_QUOTES: Final = frozenset("'\"")
_TWO_CHAR_OPS: Final = frozenset(
    {"..", "&&", "||", "==", "!=", "<=", ">=", ":=", "+=", "-=", "*=", "/="}
)
_ONE_CHAR_OPS: Final = frozenset("+-*/&|^~!<>=?:();")
_KEYWORDS: Final = frozenset({"true", "false"})


def _skip_garbage(source: str, i: int) -> int:
    """Consume what follows a malformed number, so it becomes one error token."""
    n = len(source)
    while i < n and (source[i] in _IDENT_CHARS or source[i] == "."):
        i += 1
    return i


def _scan_hex(source: str, i: int) -> tuple[int, bool]:
    """Scan ``0x...`` from ``i`` (at the ``0``); return (end, is_error)."""
    n = len(source)
    i += 2
    error = i >= n or source[i] not in _HEX_DIGITS
    while i < n and source[i] in _HEX_DIGITS:
        i += 1
    if i < n and (source[i] == "." or source[i] in _IDENT_CHARS):
        return _skip_garbage(source, i), True
    return i, error


def _scan_decimal(source: str, i: int) -> tuple[int, bool, bool]:
    """Scan a decimal number from ``i``; return (end, is_real, is_error)."""
    n = len(source)
    real = False
    while i < n and source[i] in _DIGITS:
        i += 1
    if i < n and source[i] == ".":
        nxt = source[i + 1] if i + 1 < n else ""
        if nxt == ".":
            pass  # "65..66" is 65 '..' 66
        elif nxt in _DIGITS and nxt:
            real = True
            i += 1
            while i < n and source[i] in _DIGITS:
                i += 1
        else:
            return _skip_garbage(source, i + 1), real, True  # "65." or "65.x"
    if i < n and source[i] in "eE":
        real = True
        i += 1
        if i < n and source[i] in "+-":
            i += 1
        if i >= n or source[i] not in _DIGITS:
            return i, real, True  # "3e", "3e+"
        while i < n and source[i] in _DIGITS:
            i += 1
    if i < n and source[i] in _IDENT_START:
        i += 1  # "3foo", "65.43foo"
        while i < n and source[i] in _IDENT_CHARS:
            i += 1
        return i, real, True
    return i, real, False


def tokenize(source: str) -> list[Token]:
    """Split ``source`` into tokens, ending with an ``END`` token.

    Whitespace is space, tab, CR and LF. Identifiers start with an ASCII letter, ``_`` or
    ``@`` and go on with ASCII letters, digits and ``_``. Operators match longest first.
    """
    tokens: list[Token] = []
    append = tokens.append
    n = len(source)
    i = 0
    while i < n:
        c = source[i]
        if c in _WHITESPACE:
            i += 1
            continue
        start = i
        if c in _QUOTES:
            end = source.find(c, i + 1)
            if end < 0:
                append(Token(TokenKind.ERROR, source[start:], start))
                i = n
            else:
                append(Token(TokenKind.STRING, source[start : end + 1], start))
                i = end + 1
        elif c in _DIGITS:
            if c == "0" and i + 1 < n and source[i + 1] in "xX":
                i, error = _scan_hex(source, i)
                kind = TokenKind.ERROR if error else TokenKind.INTEGER
            else:
                i, real, error = _scan_decimal(source, i)
                if error:
                    kind = TokenKind.ERROR
                else:
                    kind = TokenKind.REAL if real else TokenKind.INTEGER
            append(Token(kind, source[start:i], start))
        elif c in _IDENT_START:
            i += 1
            while i < n and source[i] in _IDENT_CHARS:
                i += 1
            text = source[start:i]
            kind = TokenKind.BOOLEAN if text in _KEYWORDS else TokenKind.IDENTIFIER
            append(Token(kind, text, start))
        elif source[i : i + 2] in _TWO_CHAR_OPS:
            append(Token(TokenKind.OP, source[i : i + 2], start))
            i += 2
        else:
            kind = TokenKind.OP if c in _ONE_CHAR_OPS else TokenKind.ERROR
            append(Token(kind, c, start))
            i += 1
    append(Token(TokenKind.END, "", n))
    return tokens
