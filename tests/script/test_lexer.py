"""The tokenizer (BT.CPP src/script_tokenizer.cpp; spec §2.1)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aiobt.script.lexer import tokenize
from aiobt.script.tokens import Token, TokenKind

INT, REAL, STR, BOOL, NAME, OP, ERR = (
    TokenKind.INTEGER,
    TokenKind.REAL,
    TokenKind.STRING,
    TokenKind.BOOLEAN,
    TokenKind.IDENTIFIER,
    TokenKind.OP,
    TokenKind.ERROR,
)


def kinds(source: str) -> list[tuple[TokenKind, str]]:
    tokens = tokenize(source)
    assert tokens[-1].kind is TokenKind.END
    assert tokens[-1].pos == len(source)
    return [(t.kind, t.text) for t in tokens[:-1]]


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        # integers
        ("42", [(INT, "42")]),
        ("0", [(INT, "0")]),
        ("0x1F", [(INT, "0x1F")]),
        ("0XfF", [(INT, "0XfF")]),
        ("007", [(INT, "007")]),
        # reals
        ("3.14", [(REAL, "3.14")]),
        ("3e2", [(REAL, "3e2")]),
        ("2E3", [(REAL, "2E3")]),
        ("3.14e-2", [(REAL, "3.14e-2")]),
        ("1e+5", [(REAL, "1e+5")]),
        # '..' after digits is the concat operator
        ("65..66", [(INT, "65"), (OP, ".."), (INT, "66")]),
        ("1..'a'", [(INT, "1"), (OP, ".."), (STR, "'a'")]),
        # malformed numbers are one error token
        ("3foo", [(ERR, "3foo")]),
        ("65.", [(ERR, "65.")]),
        ("65.x", [(ERR, "65.x")]),
        ("0x", [(ERR, "0x")]),
        ("0xG", [(ERR, "0xG")]),
        ("3e", [(ERR, "3e")]),
        ("3e+", [(ERR, "3e+")]),
        ("0X100.", [(ERR, "0X100.")]),
        ("65.43foo", [(ERR, "65.43foo")]),
        ("1.5e", [(ERR, "1.5e")]),
        ("1_000", [(ERR, "1_000")]),
        ("0x1.5", [(ERR, "0x1.5")]),
        ("1.2.3", [(REAL, "1.2"), (ERR, "."), (INT, "3")]),
        (".5", [(ERR, "."), (INT, "5")]),
        # strings
        ("'abc'", [(STR, "'abc'")]),
        ("''", [(STR, "''")]),
        ("'a \"b\" c'", [(STR, "'a \"b\" c'")]),
        ('"dq"', [(STR, '"dq"')]),  # differs from BT.CPP 4.10: double quotes are accepted
        ('"it\'s"', [(STR, '"it\'s"')]),
        ("'open", [(ERR, "'open")]),
        ('"open', [(ERR, '"open')]),
        # identifiers and booleans
        ("abc", [(NAME, "abc")]),
        ("_x1", [(NAME, "_x1")]),
        ("@root", [(NAME, "@root")]),
        ("a@b", [(NAME, "a"), (NAME, "@b")]),
        ("true false", [(BOOL, "true"), (BOOL, "false")]),
        ("True FALSE", [(NAME, "True"), (NAME, "FALSE")]),
        ("trueish", [(NAME, "trueish")]),
        ("a.b", [(NAME, "a"), (ERR, "."), (NAME, "b")]),
        ("a-b", [(NAME, "a"), (OP, "-"), (NAME, "b")]),
        # operators, longest match first
        (
            ".. && || == != <= >= := += -= *= /=",
            [
                (OP, t)
                for t in ("..", "&&", "||", "==", "!=", "<=", ">=", ":=", "+=", "-=", "*=", "/=")
            ],
        ),
        ("+ - * / & | ^ ~ ! < > = ? : ( ) ;", [(OP, c) for c in "+-*/&|^~!<>=?:();"]),
        ("+-*/&|^~!", [(OP, c) for c in "+-*/&|^~!"]),
        ("a:=-1", [(NAME, "a"), (OP, ":="), (OP, "-"), (INT, "1")]),
        ("x>=-1", [(NAME, "x"), (OP, ">="), (OP, "-"), (INT, "1")]),
        ("===", [(OP, "=="), (OP, "=")]),
        ("&&&", [(OP, "&&"), (OP, "&")]),
        # invalid characters
        ("%", [(ERR, "%")]),
        (",", [(ERR, ",")]),
        ("[", [(ERR, "[")]),
        ("#", [(ERR, "#")]),
        ("é", [(ERR, "é")]),
        # whitespace: space, tab, CR, LF only
        (" \t\r\na \n", [(NAME, "a")]),
        ("\x0ba", [(ERR, "\x0b"), (NAME, "a")]),
        ("", []),
    ],
)
def test_tokenize(source: str, expected: list[tuple[TokenKind, str]]) -> None:
    assert kinds(source) == expected


def test_token_positions_are_offsets() -> None:
    tokens = tokenize("a := 'x' ..  12")
    assert [t.pos for t in tokens] == [0, 2, 5, 9, 13, 15]


def test_token_describe() -> None:
    assert Token(TokenKind.OP, ";", 0).describe() == "';'"
    assert Token(TokenKind.END, "", 3).describe() == "end of input"


_TEXT = st.text(alphabet="ab1 ._@'\"+-*/&|^~!<>=?:();0xe%\n", max_size=40)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(_TEXT)
def test_tokens_cover_the_source(source: str) -> None:
    """Tokens appear in order, never overlap, and only whitespace lies between them."""
    tokens = tokenize(source)
    end = 0
    for token in tokens[:-1]:
        assert token.pos >= end
        assert source[end : token.pos].strip(" \t\r\n") == ""
        assert source[token.pos : token.pos + len(token.text)] == token.text
        end = token.pos + len(token.text)
    assert source[end:].strip(" \t\r\n") == ""
