"""The parse tree of a script: frozen dataclasses (BT.CPP scripting/operators.hpp ``Expr*``).

Every node keeps ``pos``, the 0-based offset of the token it comes from. Parentheses leave no
node: ``(a) := 1`` assigns ``a`` exactly like BT.CPP does.
"""

from __future__ import annotations

__all__ = (
    "Assign",
    "Binary",
    "Compare",
    "Expr",
    "Literal",
    "Name",
    "Program",
    "Ternary",
    "Unary",
    "iter_nodes",
)

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TypeAlias


@dataclass(frozen=True, slots=True)
class Literal:
    """A constant: an int (int64), a float (reals, ``true`` = 1.0, ``false`` = 0.0) or a str."""

    value: int | float | str
    pos: int


@dataclass(frozen=True, slots=True)
class Name:
    """A blackboard key or a scripting enum name, read when evaluated (``@key``: the root)."""

    key: str
    pos: int


@dataclass(frozen=True, slots=True)
class Unary:
    """``-x``, ``!x`` or ``~x``."""

    op: str
    operand: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class Binary:
    """``left OP right`` for ``+ - * / .. & | ^ && ||``: both sides are always evaluated."""

    op: str
    left: Expr
    right: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class Compare:
    """A comparison chain ``first op1 e1 op2 e2 ...``: pairwise, stops at the first false."""

    first: Expr
    rest: tuple[tuple[str, Expr], ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Ternary:
    """``condition ? then : otherwise``: only the chosen branch is evaluated."""

    condition: Expr
    then: Expr
    otherwise: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class Assign:
    """``target OP value`` for ``:= = += -= *= /=``.

    ``target`` is any expression: only a ``Name`` is assignable, anything else fails when the
    statement runs ("Assignment left operand not a blackboard entry"), as in BT.CPP.
    """

    op: str
    target: Expr
    value: Expr
    pos: int


Expr: TypeAlias = Literal | Name | Unary | Binary | Compare | Ternary | Assign


@dataclass(frozen=True, slots=True)
class Program:
    """A whole script: its statements (at least one) and its source text."""

    statements: tuple[Expr, ...]
    source: str


def _children(node: Expr) -> tuple[Expr, ...]:
    if isinstance(node, (Literal, Name)):
        return ()
    if isinstance(node, Unary):
        return (node.operand,)
    if isinstance(node, Binary):
        return (node.left, node.right)
    if isinstance(node, Compare):
        return (node.first, *(operand for _, operand in node.rest))
    if isinstance(node, Ternary):
        return (node.condition, node.then, node.otherwise)
    return (node.target, node.value)


def iter_nodes(root: Expr) -> Iterator[Expr]:
    """Every node under ``root`` (included), depth first; iterative, so any depth works."""
    stack = [root]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(_children(node)))
