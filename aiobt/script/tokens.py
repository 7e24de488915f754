"""Token kinds and tokens of the scripting language (BT.CPP scripting/any_types.hpp TokenType)."""

from __future__ import annotations

__all__ = ("ASSIGNMENT_OPS", "COMPARISON_OPS", "Token", "TokenKind")

from dataclasses import dataclass
from enum import Enum
from typing import Final


class TokenKind(Enum):
    """What a token is. Operators and punctuation are ``OP``; ``Token.text`` says which."""

    #: Decimal digits or ``0x``/``0X`` hex digits.
    INTEGER = "integer"
    #: Digits with a fraction and/or an exponent: ``3.14``, ``1e3``.
    REAL = "real"
    #: ``'text'`` or ``"text"``; ``Token.text`` includes the quotes.
    STRING = "string"
    #: ``true`` or ``false``.
    BOOLEAN = "boolean"
    #: A name, possibly starting with ``@``.
    IDENTIFIER = "identifier"
    #: An operator or punctuation: ``+``, ``:=``, ``(``, ``;``...
    OP = "operator"
    #: Text that is no token: ``%``, ``3foo``, ``0x``, an unterminated string.
    ERROR = "error"
    #: The end of the script.
    END = "end"


@dataclass(frozen=True, slots=True)
class Token:
    """One token: its kind, its source text and its 0-based offset in the script."""

    kind: TokenKind
    text: str
    pos: int

    def describe(self) -> str:
        """The token as error messages show it: ``';'``, or ``end of input``."""
        if self.kind is TokenKind.END:
            return "end of input"
        return f"'{self.text}'"


COMPARISON_OPS: Final = frozenset({"==", "!=", "<", ">", "<=", ">="})
ASSIGNMENT_OPS: Final = frozenset({":=", "=", "+=", "-=", "*=", "/="})
