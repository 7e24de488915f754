"""The Pratt parser (BT.CPP src/script_parser.cpp; spec §2.2, §2.3)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aiobt.errors import ScriptSyntaxError
from aiobt.script import validate_script
from aiobt.script.nodes import (
    Assign,
    Binary,
    Compare,
    Expr,
    Literal,
    Name,
    Ternary,
    Unary,
    iter_nodes,
)
from aiobt.script.parser import MAX_NESTING, parse_program


def sexpr(node: Expr) -> str:
    """A parse tree as an s-expression: ``(+ 1 (* 2 3))``."""
    if isinstance(node, Literal):
        return repr(node.value)
    if isinstance(node, Name):
        return node.key
    if isinstance(node, Unary):
        return f"({node.op} {sexpr(node.operand)})"
    if isinstance(node, Binary):
        return f"({node.op} {sexpr(node.left)} {sexpr(node.right)})"
    if isinstance(node, Compare):
        rest = " ".join(f"{op} {sexpr(e)}" for op, e in node.rest)
        return f"(cmp {sexpr(node.first)} {rest})"
    if isinstance(node, Ternary):
        return f"(? {sexpr(node.condition)} {sexpr(node.then)} {sexpr(node.otherwise)})"
    return f"({node.op} {sexpr(node.target)} {sexpr(node.value)})"


def parse(source: str) -> str:
    return " ; ".join(sexpr(s) for s in parse_program(source).statements)


@pytest.mark.parametrize(
    ("source", "tree"),
    [
        # literals
        ("42", "42"),
        ("0x1F", "31"),
        ("0XfF", "255"),
        ("9223372036854775807", "9223372036854775807"),
        ("0x7FFFFFFFFFFFFFFF", "9223372036854775807"),
        ("00000000000000000000000001", "1"),
        ("3.5", "3.5"),
        ("1e3", "1000.0"),
        ("1.5e-1", "0.15"),
        ("'abc'", "'abc'"),
        ('"dq"', "'dq'"),
        ("''", "''"),
        ("true", "1.0"),
        ("false", "0.0"),
        ("True", "True"),
        ("@g", "@g"),
        ("(((x)))", "x"),
        # arithmetic: left-associative (4.10; 4.8 had - and / right-associative)
        ("5-2+1", "(+ (- 5 2) 1)"),
        ("10-3-2", "(- (- 10 3) 2)"),
        ("12/3/2", "(/ (/ 12 3) 2)"),
        ("2+3*4", "(+ 2 (* 3 4))"),
        ("2*3+4", "(+ (* 2 3) 4)"),
        ("(2+3)*4", "(* (+ 2 3) 4)"),
        ("a..b..c", "(.. (.. a b) c)"),
        ("1 .. 'x' + 'y'", "(+ (.. 1 'x') 'y')"),
        ("1+2 .. 'x'", "(.. (+ 1 2) 'x')"),
        # prefix operators bind tightest
        ("-2*3", "(* (- 2) 3)"),
        ("- -3", "(- (- 3))"),
        ("!a == b", "(cmp (! a) == b)"),
        ("~a & b", "(& (~ a) b)"),
        ("!!x", "(! (! x))"),
        ("-x.. 'a'", "(.. (- x) 'a')"),
        # bitwise binds tighter than comparison (unlike C)
        ("6 & 3 == 2", "(cmp (& 6 3) == 2)"),
        ("6|3&5", "(| 6 (& 3 5))"),
        ("1|2^3", "(^ (| 1 2) 3)"),
        ("a | b < c", "(cmp (| a b) < c)"),
        # comparison chains
        ("1<2<3", "(cmp 1 < 2 < 3)"),
        ("1 < 2 == 1", "(cmp 1 < 2 == 1)"),
        ("a+1 >= b*2 != c", "(cmp (+ a 1) >= (* b 2) != c)"),
        ("(1<2)<3", "(cmp (cmp 1 < 2) < 3)"),
        # logic: && tighter than ||, both below comparison
        ("a || b && c", "(|| a (&& b c))"),
        ("a && b || c", "(|| (&& a b) c)"),
        ("a < b && c > d", "(&& (cmp a < b) (cmp c > d))"),
        ("true && false || true", "(|| (&& 1.0 0.0) 1.0)"),
        # ternary
        ("c ? 1 : 2", "(? c 1 2)"),
        ("a ? b : c ? d : e", "(? a b (? c d e))"),
        ("0 ? 2 : 0 ? 3 : 4", "(? 0 2 (? 0 3 4))"),
        ("a || b ? c : d", "(? (|| a b) c d)"),
        ("c ? x := 5 : 3", "(? c (:= x 5) 3)"),
        ("c ? 1 : 2 + 3", "(? c 1 (+ 2 3))"),
        ("(c ? 1 : 2) + 3", "(+ (? c 1 2) 3)"),
        # assignments: right side is a full expression, chains nest to the right
        ("a := 1", "(:= a 1)"),
        ("a = b", "(= a b)"),
        ("a += 1", "(+= a 1)"),
        ("a -= 1", "(-= a 1)"),
        ("a *= 2", "(*= a 2)"),
        ("a /= 2", "(/= a 2)"),
        ("a := b := 3", "(:= a (:= b 3))"),
        ("x := y > 3 ? 'big' : 'small'", "(:= x (? (cmp y > 3) 'big' 'small'))"),
        ("r := (x := 3) + 1", "(:= r (+ (:= x 3) 1))"),
        ("(a) := 1", "(:= a 1)"),
        ("@g := @h + 1", "(:= @g (+ @h 1))"),
        # a non-name target parses; it fails when the statement runs
        ("'hello' = 'world'", "(= 'hello' 'world')"),
        ("a + b := 3", "(:= (+ a b) 3)"),
        ("-a := 3", "(:= (- a) 3)"),
        ("1 || y := 2", "(:= (|| 1 y) 2)"),
        # statements: ';' optional between them, trailing and repeated ';' accepted
        ("a:=1; b:=2", "(:= a 1) ; (:= b 2)"),
        ("a:=1 b:=2", "(:= a 1) ; (:= b 2)"),
        ("r:=1;", "(:= r 1)"),
        ("r:=1;;;", "(:= r 1)"),
        ("a b c", "a ; b ; c"),
        ("1 2", "1 ; 2"),
        ("a:=1\nb:=2", "(:= a 1) ; (:= b 2)"),
        ("x := 1 ? 2 : 3 y := 4", "(:= x (? 1 2 3)) ; (:= y 4)"),
    ],
)
def test_parse_tree(source: str, tree: str) -> None:
    assert parse(source) == tree


@pytest.mark.parametrize(
    ("source", "detail", "pos"),
    [
        ("", "Empty Script", 0),
        ("   ", "Empty Script", 0),
        ("\n\t", "Empty Script", 0),
        (";", "Expected operand (got ';')", 0),
        (";r:=1", "Expected operand (got ';')", 0),
        ("r := ", "Expected operand (got end of input)", 5),
        ("1 +", "Expected operand (got end of input)", 3),
        ("r:= 1 ? 2 : 3 := 4", "Expected operand (got ':=')", 14),
        ("a := )", "Expected operand (got ')')", 5),
        ("(1,2)", "expected ')' (got ',')", 2),
        (",", "Invalid token ','", 0),
        ("r:= (1;2)", "expected ')' (got ';')", 6),
        ("(1", "expected ')' (got end of input)", 2),
        ("(1 2)", "expected ')' (got '2')", 3),
        ("c ? 1", "expected ':' in ternary expression (got end of input)", 5),
        ("c ? 1 ; 2", "expected ':' in ternary expression (got ';')", 6),
        ("r:=3 %2", "Invalid token '%'", 5),
        ("n:=.5", "Invalid token '.'", 3),
        ("m2:=0x", "Invalid token '0x'", 4),
        ("a.b", "Invalid token '.'", 1),
        ("1.2.3", "Invalid token '.'", 3),
        ("x := 3foo", "Invalid token '3foo'", 5),
        ("x := 65.", "Invalid token '65.'", 5),
        ("x := 'open", "Invalid token ''open'", 5),
        ("x := [1]", "Invalid token '['", 5),
        (
            "f:=99999999999999999999",
            "Integer literal 99999999999999999999 is out of the int64 range",
            3,
        ),
        ("9223372036854775808", "Integer literal 9223372036854775808 is out of the int64 range", 0),
        ("0xFFFFFFFFFFFFFFFF", "Integer literal 0xFFFFFFFFFFFFFFFF is out of the int64 range", 0),
        ("x := 1e400", "Can't convert string [1e400] to double", 5),
        ("x := 1e-400", "Can't convert string [1e-400] to double", 5),
    ],
)
def test_syntax_errors(source: str, detail: str, pos: int) -> None:
    with pytest.raises(ScriptSyntaxError) as info:
        parse_program(source)
    error = info.value
    assert error.detail == detail
    assert error.pos == pos
    assert error.script == source
    assert isinstance(error, ValueError)
    with pytest.raises(ScriptSyntaxError):
        validate_script(source)


def test_syntax_error_shows_line_column_and_caret() -> None:
    with pytest.raises(ScriptSyntaxError) as info:
        parse_program("a := 1;\nb := (2;")
    assert str(info.value) == (
        "expected ')' (got ';') (at line 2, column 8)\n    b := (2;\n           ^"
    )
    assert (info.value.line, info.value.column) == (2, 8)


def test_positions_are_recorded() -> None:
    (statement,) = parse_program("ab := cd + 12").statements
    assert isinstance(statement, Assign)
    assert statement.pos == 3
    assert isinstance(statement.target, Name)
    assert statement.target.pos == 0
    assert isinstance(statement.value, Binary)
    assert (statement.value.pos, statement.value.left.pos, statement.value.right.pos) == (9, 6, 11)


def test_program_keeps_its_source() -> None:
    program = parse_program("a:=1")
    assert program.source == "a:=1"
    assert len(program.statements) == 1


class TestLimits:
    """No input exhausts the Python stack: deep nesting fails cleanly, flat chains parse."""

    @pytest.mark.parametrize(
        "source",
        [
            "(" * 10_000 + "1" + ")" * 10_000,
            "-" * 10_000 + "1",
            "!" * 10_000 + "1",
            "a := " * 10_000 + "1",
            "1 ? 2 : " * 10_000 + "3",
            "1 + (" * 10_000 + "1" + ")" * 10_000,
        ],
    )
    def test_deep_nesting_is_a_syntax_error(self, source: str) -> None:
        with pytest.raises(ScriptSyntaxError, match=r"too deeply nested") as info:
            parse_program(source)
        assert str(MAX_NESTING) in info.value.detail

    def test_nesting_just_below_the_limit_parses(self) -> None:
        depth = MAX_NESTING - 1
        (statement,) = parse_program("(" * depth + "1" + ")" * depth).statements
        assert statement == Literal(1, depth)

    @pytest.mark.parametrize("op", ["+", "*", "..", "&&", "||", "<", "|"])
    def test_long_flat_chain_parses(self, op: str) -> None:
        (statement,) = parse_program(op.join(["1"] * 30_000)).statements
        assert sum(1 for _ in iter_nodes(statement)) >= 30_000


_ATOMS = st.sampled_from(["1", "x", "'s'", "2.5", "true", "@g"])
_BINARY = st.sampled_from(["+", "-", "*", "/", "..", "&", "|", "^", "&&", "||", "<", "==", ">="])


@st.composite
def _expressions(draw: st.DrawFn, depth: int = 0) -> str:
    if depth > 3 or draw(st.booleans()):
        return draw(_ATOMS)
    choice = draw(st.integers(0, 3))
    if choice == 0:
        return f"({draw(_expressions(depth + 1))})"
    if choice == 1:
        return draw(st.sampled_from(["-", "!", "~"])) + draw(_expressions(depth + 1))
    if choice == 2:
        cond, then, other = (draw(_expressions(depth + 1)) for _ in range(3))
        return f"({cond} ? {then} : {other})"
    left, right = draw(_expressions(depth + 1)), draw(_expressions(depth + 1))
    return f"{left} {draw(_BINARY)} {right}"


@settings(max_examples=200, deadline=None, derandomize=True)
@given(_expressions())
def test_fully_parenthesised_print_reparses_to_the_same_tree(source: str) -> None:
    """Printing a tree with explicit parentheses and parsing it again changes nothing."""
    (tree,) = parse_program(source).statements

    def show(node: Expr) -> str:
        if isinstance(node, Literal):
            value = node.value
            if isinstance(value, str):
                return f"'{value}'"
            return repr(value)
        if isinstance(node, Name):
            return node.key
        if isinstance(node, Unary):
            return f"({node.op}{show(node.operand)})"
        if isinstance(node, Binary):
            return f"({show(node.left)} {node.op} {show(node.right)})"
        if isinstance(node, Compare):
            return "(" + show(node.first) + "".join(f" {o} {show(e)}" for o, e in node.rest) + ")"
        if isinstance(node, Ternary):
            return f"({show(node.condition)} ? {show(node.then)} : {show(node.otherwise)})"
        return f"({show(node.target)} {node.op} {show(node.value)})"

    (again,) = parse_program(show(tree)).statements
    assert sexpr(again) == sexpr(tree)
