"""The parser: tokens -> parse tree, a Pratt parser with BT.CPP 4.10's binding powers
(src/script_parser.cpp).

Every construct of the 4.10 grammar parses the same way. Nesting (parentheses, prefix
operators, right operands, ternaries, assignments) is limited to :data:`MAX_NESTING` levels so
that no input can exhaust the Python stack; long flat chains such as ``1+1+...+1`` are built
by a loop, not by recursion. Differs from BT.CPP: an integer literal beyond int64 is a syntax
error (BT.CPP 4.10 silently reads it as 0).
"""

from __future__ import annotations

__all__ = ("MAX_NESTING", "parse_program")

from typing import Final

from aiobt.convert import INT64_MAX, parse_double_prefix
from aiobt.errors import ScriptSyntaxError
from aiobt.script.lexer import tokenize
from aiobt.script.nodes import (
    Assign,
    Binary,
    Compare,
    Expr,
    Literal,
    Name,
    Program,
    Ternary,
    Unary,
)
from aiobt.script.tokens import ASSIGNMENT_OPS, COMPARISON_OPS, Token, TokenKind

#: How deeply expressions may nest before the parser gives up with a ScriptSyntaxError.
MAX_NESTING: Final = 200

# Binding powers: higher binds tighter (BT.CPP script_parser.cpp leftBP()).
_ASSIGNMENT_BP: Final = 2
_TERNARY_BP: Final = 4
_LOGIC_OR_BP: Final = 6
_LOGIC_AND_BP: Final = 8
_COMPARISON_BP: Final = 10
_BIT_OR_BP: Final = 12
_BIT_AND_BP: Final = 14
_ADDITIVE_BP: Final = 16
_MULTIPLICATIVE_BP: Final = 18
_PREFIX_BP: Final = 20

_LEFT_BP: Final[dict[str, int]] = {
    **dict.fromkeys(ASSIGNMENT_OPS, _ASSIGNMENT_BP),
    "?": _TERNARY_BP,
    "||": _LOGIC_OR_BP,
    "&&": _LOGIC_AND_BP,
    **dict.fromkeys(COMPARISON_OPS, _COMPARISON_BP),
    "|": _BIT_OR_BP,
    "^": _BIT_OR_BP,
    "&": _BIT_AND_BP,
    "+": _ADDITIVE_BP,
    "-": _ADDITIVE_BP,
    "..": _ADDITIVE_BP,
    "*": _MULTIPLICATIVE_BP,
    "/": _MULTIPLICATIVE_BP,
}
_PREFIX_OPS: Final = frozenset({"-", "!", "~"})


class _Parser:
    __slots__ = ("_depth", "_i", "_source", "_tokens")

    def __init__(self, source: str) -> None:
        self._source = source
        self._tokens = tokenize(source)
        self._i = 0
        self._depth = 0

    def _fail(self, detail: str, pos: int) -> ScriptSyntaxError:
        return ScriptSyntaxError(detail, self._source, pos)

    def _peek(self) -> Token:
        return self._tokens[self._i]

    def _advance(self) -> Token:
        token = self._tokens[self._i]
        if token.kind is not TokenKind.END:
            self._i += 1
        return token

    def _expect(self, text: str, detail: str) -> None:
        token = self._peek()
        if token.kind is not TokenKind.OP or token.text != text:
            raise self._fail(f"{detail} (got {token.describe()})", token.pos)
        self._advance()

    def parse(self) -> Program:
        statements: list[Expr] = []
        while self._peek().kind is not TokenKind.END:
            statements.append(self._expression(0))
            while self._peek().text == ";" and self._peek().kind is TokenKind.OP:
                self._advance()
        if not statements:
            raise self._fail("Empty Script", 0)
        return Program(tuple(statements), self._source)

    def _expression(self, min_bp: int) -> Expr:
        self._depth += 1
        if self._depth > MAX_NESTING:
            raise self._fail(
                f"Script too deeply nested (more than {MAX_NESTING} levels)", self._peek().pos
            )
        left = self._prefix()
        while True:
            token = self._peek()
            if token.kind is not TokenKind.OP:
                break
            op = token.text
            lbp = _LEFT_BP.get(op, -1)
            if lbp < min_bp or lbp < 0:
                break
            if op in ASSIGNMENT_OPS:
                self._advance()
                left = Assign(op, left, self._expression(0), token.pos)
                break
            if op == "?":
                self._advance()
                then = self._expression(0)
                self._expect(":", "expected ':' in ternary expression")
                left = Ternary(left, then, self._expression(_TERNARY_BP), token.pos)
                break
            if op in COMPARISON_OPS:
                rest: list[tuple[str, Expr]] = []
                while self._peek().kind is TokenKind.OP and self._peek().text in COMPARISON_OPS:
                    rest.append((self._advance().text, self._expression(_COMPARISON_BP + 1)))
                left = Compare(left, tuple(rest), token.pos)
                continue
            self._advance()
            left = Binary(op, left, self._expression(lbp + 1), token.pos)
        self._depth -= 1
        return left

    def _prefix(self) -> Expr:
        token = self._advance()
        kind = token.kind
        if kind is TokenKind.IDENTIFIER:
            return Name(token.text, token.pos)
        if kind is TokenKind.INTEGER:
            return Literal(self._integer(token), token.pos)
        if kind is TokenKind.REAL:
            return Literal(self._real(token), token.pos)
        if kind is TokenKind.STRING:
            return Literal(token.text[1:-1], token.pos)
        if kind is TokenKind.BOOLEAN:
            return Literal(1.0 if token.text == "true" else 0.0, token.pos)
        if kind is TokenKind.OP:
            if token.text in _PREFIX_OPS:
                return Unary(token.text, self._expression(_PREFIX_BP), token.pos)
            if token.text == "(":
                inner = self._expression(0)
                self._expect(")", "expected ')'")
                return inner
        if kind is TokenKind.ERROR:
            raise self._fail(f"Invalid token '{token.text}'", token.pos)
        raise self._fail(f"Expected operand (got {token.describe()})", token.pos)

    def _integer(self, token: Token) -> int:
        text = token.text
        hexadecimal = text[1:2] in ("x", "X")
        digits = (text[2:] if hexadecimal else text).lstrip("0") or "0"
        # Checking the length first keeps int() away from huge digit strings.
        if (
            len(digits) > (16 if hexadecimal else 19)
            or (value := int(digits, 16 if hexadecimal else 10)) > INT64_MAX
        ):
            raise self._fail(f"Integer literal {text} is out of the int64 range", token.pos)
        return value

    def _real(self, token: Token) -> float:
        value = parse_double_prefix(token.text)
        if value is None:  # out of the double range
            raise self._fail(f"Can't convert string [{token.text}] to double", token.pos)
        return value


def parse_program(source: str) -> Program:
    """Parse the script ``source``.

    Raises:
        ScriptSyntaxError: the script does not parse, or nests too deeply.
    """
    return _Parser(source).parse()
