"""Compiles a parse tree into a Python function, through the ``ast`` module.

The generated function is straight-line code over local temporaries (``_v1 = ...``): every
operator of the script becomes a statement or two, so the Python AST stays shallow whatever
the script (a 30,000-term ``1+1+...`` is a flat list of statements, built by a loop). Each
operator is emitted as an inline fast path for the common operand types, guarded by exact
type checks, with a call to a helper of ``runtime.py`` for everything else; the helpers hold
the complete semantics. What the compiler knows statically about a value (a float, a
comparison result, a string literal...) removes guards.

Safety: user text reaches the AST only as ``ast.Constant`` values (string literals, keys,
operators); identifiers are blackboard keys looked up by value, never Python names. The code
object runs in a namespace holding only the helpers, with empty builtins.

Blackboard entries are looked up once per evaluation and key where the lookup dominates the
later uses (same statement sequence, not inside a ternary branch or the tail of a comparison
chain), with a plain ``dict.get`` on the local storage first.
"""

from __future__ import annotations

__all__ = ("INLINE_LIMIT", "compile_program", "offset_code")

import ast
import bisect
import collections
import gc
import linecache
import weakref
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from types import CodeType
from typing import Any, Final

from aiobt.blackboard import EMPTY
from aiobt.convert import DOUBLE_2_63, MAX_EXACT_INT
from aiobt.errors import ScriptError, ScriptSyntaxError
from aiobt.script import runtime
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
    iter_nodes,
)

#: Scripts with more parse-tree nodes than this are compiled without inline fast paths
#: (one helper call per operator): still correct, just smaller code that compiles quickly.
INLINE_LIMIT: Final = 3000

_FUNCTION_NAME: Final = "_aiobt_script"
_M: Final = MAX_EXACT_INT
#: Ints within +-_SMALL take the inline fast paths: the compact ints CPython compares fastest.
_SMALL: Final = 2**30 - 1
_D63: Final = DOUBLE_2_63

# Static kinds of compiled values.
_FLOAT: Final = 0  # a Python float
_BOOL: Final = 1  # a Python bool standing for 1.0 / 0.0 (comparison and logic results)
_INT: Final = 2  # an int literal
_STR: Final = 3  # a str
_ANY: Final = 4  # anything (a blackboard value, an assignment result...)

# Entry binding states (see _Compiler._bound).
_READ: Final = 1  # bound unless the key is a scripting enum
_ALWAYS: Final = 2  # bound

_ARITH_OPS: Final[dict[str, type[ast.operator]]] = {
    "+": ast.Add,
    "-": ast.Sub,
    "*": ast.Mult,
    "/": ast.Div,
}
_COMPOUND_OPS: Final = {"+=": "+", "-=": "-", "*=": "*", "/=": "/"}
# BT.CPP tests the negation of each ordering (NaN makes all of them true).
_NEGATED_ORDER: Final[dict[str, type[ast.cmpop]]] = {
    "<": ast.GtE,
    ">": ast.LtE,
    "<=": ast.Gt,
    ">=": ast.Lt,
}
_STRING_ORDER: Final[dict[str, type[ast.cmpop]]] = {
    "<": ast.Lt,
    ">": ast.Gt,
    "<=": ast.LtE,
    ">=": ast.GtE,
    "==": ast.Eq,
    "!=": ast.NotEq,
}


class _NamePool:
    """The ``<aiobt script #N>`` filenames of compiled scripts.

    CPython keeps every distinct filename given to compile() alive for good (about 70 bytes
    each), so a service compiling ever new script texts (code read from the blackboard) must
    reuse them: a name is released when the code compiled under it is gone, and taken again
    before a new one is made. The names made are bounded by the scripts alive at once (the
    compile cache of aiobt.script holds 1,024), not by the scripts ever compiled.
    """

    def __init__(self) -> None:
        self._free: list[str] = []
        #: How many distinct names were made.
        self.made = 0

    def take(self) -> str:
        try:
            return self._free.pop()
        except IndexError:
            self.made += 1
            return f"<aiobt script #{self.made}>"

    def give_back(self, filename: str) -> None:
        """``filename`` was taken but not used."""
        self._free.append(filename)

    def release(self, filename: str) -> None:
        """The code of ``filename`` is gone: drop its source lines and reuse the name."""
        linecache.cache.pop(filename, None)
        self._free.append(filename)


_names = _NamePool()


def _annotate(exc: ScriptError, source: str) -> None:
    """Record which script raised (attribute ``script`` and, on 3.11+, a note)."""
    if exc.script is None:
        exc.script = source
        add_note = getattr(exc, "add_note", None)
        if add_note is not None:
            add_note(f"in script [{source}]")


#: The whole namespace of the generated code.
_HELPERS: Final[dict[str, object]] = {
    "type": type,
    "float": float,
    "int": int,
    "str": str,
    "bool": bool,
    "_int": int,
    "_EMPTY": EMPTY,
    "_ZeroDivisionError": ZeroDivisionError,
    "_ScriptError": ScriptError,
    "_annotate": _annotate,
    "_binary": runtime.binary,
    "_logic": runtime.logic,
    "_unary": runtime.unary,
    "_negate": runtime.negate,
    "_compare": runtime.compare,
    "_ternary_test": runtime.ternary_test,
    "_enum": runtime.enum_value,
    "_find": runtime.find_entry,
    "_read": runtime.read,
    "_create": runtime.create_entry,
    "_existing": runtime.existing_entry,
    "_not_assignable": runtime.not_assignable,
    "_assign": runtime.assign,
    "_compound": runtime.compound,
}


_RELEASED: Final = object()


@dataclass(slots=True)
class _Val:
    """A compiled value: a local variable or a constant, with what is known about it."""

    kind: int
    name: str | None = None
    value: Any = None
    may_be_empty: bool = False

    def ref(self) -> ast.expr:
        if self.name is not None:
            return ast.Name(self.name, ast.Load())
        if self.value is _RELEASED:
            raise AssertionError("a released value was used: this is a bug in aiobt")
        return ast.Constant(self.value)


# -- tiny AST builders -----------------------------------------------------------------------


def _load(name: str) -> ast.expr:
    return ast.Name(name, ast.Load())


def _const(value: Any) -> ast.expr:
    return ast.Constant(value)


def _call(func: str, *args: ast.expr) -> ast.expr:
    return ast.Call(_load(func), list(args), [])


def _set(name: str, value: ast.expr) -> ast.stmt:
    return ast.Assign([ast.Name(name, ast.Store())], value)


def _attr(name: str, attr: str) -> ast.expr:
    return ast.Attribute(_load(name), attr, ast.Load())


def _set_attr(name: str, attr: str, value: ast.expr) -> ast.stmt:
    return ast.Assign([ast.Attribute(_load(name), attr, ast.Store())], value)


def _bump(entry: str) -> ast.stmt:
    return ast.AugAssign(
        ast.Attribute(_load(entry), "sequence_id", ast.Store()), ast.Add(), _const(1)
    )


def _is(left: ast.expr, right: ast.expr) -> ast.expr:
    return ast.Compare(left, [ast.Is()], [right])


def _type_is(value: ast.expr, type_name: str) -> ast.expr:
    return _is(_call("type", value), _load(type_name))


def _and(tests: Sequence[ast.expr]) -> ast.expr:
    return tests[0] if len(tests) == 1 else ast.BoolOp(ast.And(), list(tests))


def _in_range(value: ast.expr, low: object, high: object) -> ast.expr:
    return ast.Compare(_const(low), [ast.LtE(), ast.LtE()], [value, _const(high)])


def _not(value: ast.expr) -> ast.expr:
    return ast.UnaryOp(ast.Not(), value)


def _locate(nodes: list[ast.stmt], line: int, column: int = 0) -> None:
    """Put every node without a location at ``line`` and ``column`` (iteratively: the tree
    may be deep).

    The location is the script's own: the line of the script and the 0-based column, in that
    line, of the operator or name the code was generated for. Tracebacks then show the
    script line, and :func:`aiobt.script.position.error_position` finds the failing operator
    from the column of the failing instruction.
    """
    stack: list[ast.AST] = list(nodes)
    pop = stack.pop
    push = stack.append
    while stack:
        node = pop()
        if "lineno" in node._attributes:
            if hasattr(node, "lineno"):
                continue  # located already, with everything below it
            node.lineno = node.end_lineno = line  # type: ignore[attr-defined]
            node.col_offset = column  # type: ignore[attr-defined]
            node.end_col_offset = column + 1  # type: ignore[attr-defined]
        for field in node._fields:
            value = getattr(node, field, None)
            if isinstance(value, list):
                for item in value:
                    if isinstance(item, ast.AST):
                        push(item)
            elif isinstance(value, ast.AST):
                push(value)


_NUMERIC: Final = (_FLOAT, _BOOL, _INT)


def _static_type(value: _Val) -> str | None:
    """The runtime type a value is known to have, None if unknown, "?" if no fast path."""
    kind = value.kind
    if kind == _FLOAT:
        return "float"
    if kind == _BOOL:
        return "bool"
    if kind == _STR:
        return "str"
    if kind == _INT:
        return "intc" if -_M <= value.value <= _M else "?"
    return None if value.name is not None else "?"


def _all_numeric(types: tuple[str, ...]) -> bool:
    return all(t in ("float", "int", "bool", "intc") for t in types)


def _number_ref(value: _Val, own: str, other: str, *, arith: bool) -> ast.expr:
    """An operand on a numeric fast path; an int literal takes the type of the other side
    (a float for arithmetic, whose result must be a double)."""
    if own == "intc" and (arith or other != "int"):
        return _const(float(value.value))
    return value.ref()


def _bool_ref(value: _Val, own: str) -> ast.expr | None:
    """An operand of && / || as a Python bool, or None when it needs the helper."""
    if own == "bool":
        return value.ref()
    if own == "float":
        return ast.Compare(value.ref(), [ast.NotEq()], [_const(0.0)])
    if own == "intc" and value.value in (0, 1):
        return _const(value.value == 1)
    return None


class _Compiler:
    def __init__(self, program: Program, *, inline: bool, offset_lines: bool = False) -> None:
        self._program = program
        self._inline = inline
        #: Locate code at line ``offset + 1`` instead of (line, column): see ``offset_code``.
        self._offset_lines = offset_lines
        self._body: list[ast.stmt] = []
        self._free: list[str] = []
        self._ntemp = 0
        #: key -> the local variable holding its Entry.
        self._entry_names: dict[str, str] = {}
        #: key -> _READ / _ALWAYS: the entry variable is bound at the current point.
        self._bound: dict[str, int] = {}
        self._uses_storage = False
        #: key -> how many times the program names it (read or assigned).
        self._key_uses = collections.Counter(
            node.key
            for statement in program.statements
            for node in iter_nodes(statement)
            if isinstance(node, Name)
        )
        #: Compiling the variant that runs when ``enums`` is empty: no enum checks.
        self._no_enums = False
        #: An enum check was emitted (so an enum-free variant is worth having).
        self._enum_checks = False
        self._line_starts = [0] + [i + 1 for i, c in enumerate(program.source) if c == "\n"]
        #: The script offset of the node being compiled: where emitted code is located.
        self._pos = 0

    # -- plumbing ----------------------------------------------------------------------------

    def _temp(self) -> str:
        if self._free:
            return self._free.pop()
        self._ntemp += 1
        return f"_v{self._ntemp}"

    def _release(self, *values: _Val) -> None:
        for value in values:
            if value.name is not None and value.name.startswith("_v"):
                self._free.append(value.name)
                value.name, value.value = None, _RELEASED  # must not be used again

    def _emit(self, *stmts: ast.stmt) -> None:
        if self._offset_lines:
            _locate(list(stmts), self._pos + 1)
        else:
            line = self._line_of(self._pos)
            _locate(list(stmts), line, self._pos - self._line_starts[line - 1])
        self._body.extend(stmts)

    @contextmanager
    def _at(self, pos: int) -> Iterator[None]:
        """Code emitted inside is located at script offset ``pos``."""
        saved = self._pos
        self._pos = pos
        try:
            yield
        finally:
            self._pos = saved

    @contextmanager
    def _block(self, into: list[ast.stmt]) -> Iterator[None]:
        saved = self._body
        self._body = into
        try:
            yield
        finally:
            self._body = saved

    @contextmanager
    def _conditional(self) -> Iterator[None]:
        """Code that may not run: entry bindings made inside do not survive it."""
        saved = dict(self._bound)
        try:
            yield
        finally:
            self._bound = saved

    def _line_of(self, pos: int) -> int:
        return bisect.bisect_right(self._line_starts, pos)

    def _entry_name(self, key: str) -> str:
        name = self._entry_names.get(key)
        if name is None:
            name = self._entry_names[key] = f"_e{len(self._entry_names)}"
        return name

    # -- program -----------------------------------------------------------------------------

    def compile(self) -> ast.Module:
        body = self._statements()
        if self._inline and self._enum_checks:
            # Most callers pass no scripting enums: a copy of the body without the per-read
            # ``enums and key in enums`` tests runs then (the same code with those tests
            # known false). Both copies end with a return.
            self._body, self._bound, self._free = [], {}, []
            self._no_enums = True
            fast = self._statements()
            body = [ast.If(_not(_load("enums")), fast, []), *body]
        prologue: list[ast.stmt] = []
        if self._uses_storage:
            prologue.append(_set("_st", _attr("bb", "_storage")))
        handler = ast.ExceptHandler(
            _load("_ScriptError"),
            "_exc",
            [
                ast.Expr(_call("_annotate", _load("_exc"), _const(self._program.source))),
                ast.Raise(),
            ],
        )
        guarded: list[ast.stmt] = [ast.Try(body, [handler], [], [])]
        args = ast.arguments(
            posonlyargs=[],
            args=[ast.arg("bb"), ast.arg("enums")],
            vararg=None,
            kwonlyargs=[],
            kw_defaults=[],
            kwarg=None,
            defaults=[_const(None)],
        )
        function = ast.FunctionDef(
            name=_FUNCTION_NAME,
            args=args,
            body=prologue + guarded,
            decorator_list=[],
            returns=None,
            type_comment=None,
        )
        _locate([function], 1)
        return ast.Module([function], [])

    def _statements(self) -> list[ast.stmt]:
        """Emit every statement of the program into ``self._body``; return it."""
        statements = self._program.statements
        body = self._body
        for index, statement in enumerate(statements):
            with self._at(statement.pos):
                self._statement(statement, index == len(statements) - 1)
        return body

    def _statement(self, statement: Expr, last: bool) -> None:
        body = self._body
        start = len(body)
        if isinstance(statement, Assign):
            entry = self._assignment(statement)
            if last:
                result: ast.expr = _attr(entry, "value") if entry else _const(None)
                self._emit(ast.Return(result))
            return
        value = self._expr(statement)
        if last:
            ref = value.ref()
            previous = body[-1] if len(body) > start else None
            if (
                value.name is not None
                and isinstance(previous, ast.Assign)
                and isinstance(previous.targets[0], ast.Name)
                and previous.targets[0].id == value.name
            ):
                # ``_v = <expr>; return _v``: return the expression itself.
                body.pop()
                ref = previous.value
            if value.kind == _BOOL:
                ref = ast.IfExp(ref, _const(1.0), _const(0.0))
            self._emit(ast.Return(ref))
        self._release(value)

    # -- expressions -------------------------------------------------------------------------

    def _expr(self, node: Expr) -> _Val:
        with self._at(node.pos):
            return self._expr_here(node)

    def _expr_here(self, node: Expr) -> _Val:
        if isinstance(node, Literal):
            value = node.value
            if isinstance(value, str):
                return _Val(_STR, value=value)
            if isinstance(value, float):
                return _Val(_FLOAT, value=value)
            return _Val(_INT, value=value)
        if isinstance(node, Name):
            return self._read(node.key)
        if isinstance(node, Binary):
            return self._binary_chain(node)
        if isinstance(node, Compare):
            return self._compare(node)
        if isinstance(node, Unary):
            return self._unary(node)
        if isinstance(node, Ternary):
            return self._ternary(node)
        entry = self._assignment(node)
        result = self._temp()
        self._emit(_set(result, _attr(entry, "value") if entry else _const(None)))
        return _Val(_ANY, result)

    def _materialize(self, value: _Val) -> _Val:
        """A comparison/logic result as the float 1.0 / 0.0."""
        if value.kind != _BOOL:
            return value
        if value.name is None:
            return _Val(_FLOAT, value=1.0 if value.value else 0.0)
        result = self._temp()
        self._emit(_set(result, ast.IfExp(value.ref(), _const(1.0), _const(0.0))))
        self._release(value)
        return _Val(_FLOAT, result)

    def _read(self, key: str) -> _Val:
        result = self._temp()
        if not self._inline:
            self._emit(_set(result, _call("_read", _load("bb"), _const(key), _load("enums"))))
            return _Val(_ANY, result, may_be_empty=True)
        single = key not in self._bound and self._key_uses[key] == 1
        read: list[ast.stmt]
        if single:
            # The only mention of the key: no entry variable, ``(<lookup>).value`` at once.
            found = self._lookup_expr(key, "_find", ())
            read = [_set(result, ast.Attribute(found, "value", ast.Load()))]
        else:
            entry = self._entry_name(key)
            lookup: list[ast.stmt] = []
            if key not in self._bound:
                lookup = self._lookup(entry, key, "_find", ())
            read = [*lookup, _set(result, _attr(entry, "value"))]
        if key.startswith("@") or self._no_enums:
            self._emit(*read)
        else:
            self._enum_checks = True
            is_enum = ast.BoolOp(
                ast.And(), [_load("enums"), ast.Compare(_const(key), [ast.In()], [_load("enums")])]
            )
            enum = _set(result, _call("_enum", _load("enums"), _const(key)))
            self._emit(ast.If(is_enum, [enum], read))
        if not single:
            self._bound.setdefault(key, _READ)
        return _Val(_ANY, result, may_be_empty=True)

    def _lookup(
        self, entry: str, key: str, helper: str, extra: tuple[ast.expr, ...]
    ) -> list[ast.stmt]:
        """``entry = <local dict hit> or helper(bb, key, ...)`` (``@key``: the helper only)."""
        return [_set(entry, self._lookup_expr(key, helper, extra))]

    def _lookup_expr(self, key: str, helper: str, extra: tuple[ast.expr, ...]) -> ast.expr:
        slow = _call(helper, _load("bb"), _const(key), *extra)
        if key.startswith("@"):
            return slow
        self._uses_storage = True
        get = ast.Call(ast.Attribute(_load("_st"), "get", ast.Load()), [_const(key)], [])
        # An Entry is always truthy, so ``or`` only falls back on a miss.
        return ast.BoolOp(ast.Or(), [get, slow])

    # -- fast-path dispatch -------------------------------------------------------------------

    def _dispatch(
        self,
        operands: tuple[_Val, ...],
        candidates: tuple[str, ...],
        build: Callable[[tuple[str, ...]], list[ast.stmt] | None],
        slow: Callable[[], list[ast.stmt]],
    ) -> None:
        """Emit ``if <types are T>: fast(T) elif ...: ... else: slow()``.

        Each operand of kind _ANY tries each candidate runtime type in turn (all of them the
        same one); static operands keep their static type. ``build(types)`` returns the
        statements of a fast path, or None when those types have none. The candidate
        ``"int"`` only covers ints within +-(2**30 - 1), where every operation is exact and
        the precision check of BT.CPP cannot fail; larger ints take the slow path.
        """
        if not self._inline:
            self._emit(*slow())
            return
        statics: list[str | None] = []
        for value in operands:
            static = _static_type(value)
            if static == "?":
                self._emit(*slow())
                return
            statics.append(static)
        dynamic = [i for i, static in enumerate(statics) if static is None]
        built: list[tuple[str, list[ast.stmt]]] = []
        for candidate in candidates if dynamic else ("",):
            types = tuple(candidate if static is None else static for static in statics)
            body = build(types)
            if body is not None:
                built.append((candidate, body))
        # One fast path: ``type(x) is T`` in its test; several: type(x) kept in a local.
        single = len(built) == 1
        type_vars = {i: ("_ty", "_tz")[n] for n, i in enumerate(dynamic)}
        cases: list[tuple[list[ast.expr], list[ast.stmt]]] = []
        for candidate, body in built:
            tests: list[ast.expr] = []
            for i in dynamic:
                of = _call("type", operands[i].ref()) if single else _load(type_vars[i])
                tests.append(_is(of, _load(candidate)))
                if candidate == "int":
                    ref = operands[i].ref
                    tests.append(ast.Compare(ref(), [ast.GtE()], [_const(-_SMALL)]))
                    tests.append(ast.Compare(ref(), [ast.LtE()], [_const(_SMALL)]))
            cases.append((tests, body))
        if not cases:
            self._emit(*slow())
            return
        if not dynamic:
            self._emit(*cases[0][1])
            return
        if not single:
            for i in dynamic:
                self._emit(_set(type_vars[i], _call("type", operands[i].ref())))
        chain = slow()
        for tests, body in reversed(cases):
            chain = [ast.If(_and(tests), body, chain)]
        self._emit(*chain)

    # -- operators ---------------------------------------------------------------------------

    def _binary_chain(self, node: Binary) -> _Val:
        # A left-associative chain is a left spine of Binary nodes: walk it with a loop.
        spine: list[Binary] = []
        current: Expr = node
        while isinstance(current, Binary):
            spine.append(current)
            current = current.left
        accumulator = self._expr(current)
        for binary in reversed(spine):
            right = self._expr(binary.right)
            with self._at(binary.pos):
                accumulator = self._binary(binary.op, accumulator, right)
        return accumulator

    def _binary(self, op: str, left: _Val, right: _Val) -> _Val:
        if op in ("&&", "||"):
            return self._logic(op, left, right)
        result = self._temp()

        def slow() -> list[ast.stmt]:
            return [_set(result, _call("_binary", _const(op), left.ref(), right.ref()))]

        if op in _ARITH_OPS:
            numeric = left.kind in _NUMERIC and right.kind in _NUMERIC
            kind = _FLOAT if numeric or op != "+" else _ANY

            def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
                if not _all_numeric(types):
                    return None
                l_ref = _number_ref(left, types[0], types[1], arith=True)
                r_ref = _number_ref(right, types[1], types[0], arith=True)
                expr: ast.expr = ast.BinOp(l_ref, _ARITH_OPS[op](), r_ref)
                is_float = "float" in types or "intc" in types
                if op != "/" and not is_float:
                    expr = ast.BinOp(expr, ast.Mult(), _const(1.0))  # int op int -> double
                fast: list[ast.stmt] = [_set(result, expr)]
                if op == "/" and not (right.name is None and right.value):
                    handler = ast.ExceptHandler(_load("_ZeroDivisionError"), None, slow())
                    fast = [ast.Try(fast, [handler], [], [])]
                return fast

            self._dispatch((left, right), ("int", "float", "bool"), build, slow)
        elif op == "..":
            kind = _STR

            def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
                if types != ("str", "str"):
                    return None
                return [_set(result, ast.BinOp(left.ref(), ast.Add(), right.ref()))]

            self._dispatch((left, right), ("str",), build, slow)
        else:  # & | ^ : always the helper (checked int64 conversions)
            kind = _FLOAT
            self._emit(*slow())
        self._release(left, right)
        return _Val(kind, result)

    def _logic(self, op: str, left: _Val, right: _Val) -> _Val:
        result = self._temp()

        def slow() -> list[ast.stmt]:
            return [_set(result, _call("_logic", _const(op), left.ref(), right.ref()))]

        def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
            l_bool = _bool_ref(left, types[0])
            r_bool = _bool_ref(right, types[1])
            if l_bool is None or r_bool is None:
                return None
            bool_op: ast.boolop = ast.And() if op == "&&" else ast.Or()
            fast = [_set(result, ast.BoolOp(bool_op, [l_bool, r_bool]))]
            # A negative double is no bool for BT.CPP (bool counts as unsigned).
            signs = [
                ast.Compare(value.ref(), [ast.GtE()], [_const(0.0)])
                for value, kind in ((left, types[0]), (right, types[1]))
                if kind == "float" and not (value.name is None and value.value >= 0.0)
            ]
            return [ast.If(_and(signs), fast, slow())] if signs else fast

        self._dispatch((left, right), ("float", "bool"), build, slow)
        self._release(left, right)
        return _Val(_BOOL, result)

    def _unary(self, node: Unary) -> _Val:
        op = node.op
        operand = self._expr(node.operand)
        foldable = operand.kind == _FLOAT or (operand.kind == _INT and -_M <= operand.value <= _M)
        if op != "~" and operand.name is None and foldable:  # fold the constant
            number = float(operand.value)
            if op == "-":
                return _Val(_FLOAT, value=-number)
            return _Val(_BOOL, value=number == 0.0)
        result = self._temp()
        helper = "_negate" if op == "!" else "_unary"

        def slow() -> list[ast.stmt]:
            args = (operand.ref(),) if op == "!" else (_const(op), operand.ref())
            return [_set(result, _call(helper, *args))]

        def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
            (kind,) = types
            ref = operand.ref()
            expr: ast.expr
            if op == "~" or kind not in ("float", "int", "bool"):
                return None
            if op == "-":
                if kind == "float":
                    expr = ast.UnaryOp(ast.USub(), ref)
                else:
                    expr = ast.BinOp(ref, ast.Mult(), _const(-1.0))
            elif kind == "bool":
                expr = _not(ref)
            else:
                expr = ast.Compare(ref, [ast.Eq()], [_const(0.0 if kind == "float" else 0)])
            return [_set(result, expr)]

        self._dispatch((operand,), ("int", "float", "bool"), build, slow)
        self._release(operand)
        return _Val(_BOOL if op == "!" else _FLOAT, result)

    def _compare(self, node: Compare) -> _Val:
        result = self._temp()
        left = self._expr(node.first)
        saved: dict[str, int] | None = None
        for index, (op, operand) in enumerate(node.rest):
            if index == 0:
                right = self._expr(operand)
                self._pair(result, op, left, right)
            else:
                # Later operands run only while the chain holds: a conditional region.
                if saved is None:
                    saved = dict(self._bound)
                block: list[ast.stmt] = []
                with self._block(block):
                    right = self._expr(operand)
                    self._pair(result, op, left, right)
                self._emit(ast.If(_load(result), block, []))
            self._release(left)
            left = right
        self._release(left)
        if saved is not None:
            self._bound = saved
        return _Val(_BOOL, result)

    def _pair(self, result: str, op: str, left: _Val, right: _Val) -> None:
        def slow() -> list[ast.stmt]:
            call = _call("_compare", _const(op), left.ref(), right.ref(), _load("enums"))
            return [_set(result, call)]

        def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
            if types == ("str", "str"):
                text = ast.Compare(left.ref(), [_STRING_ORDER[op]()], [right.ref()])
                return [_set(result, text)]
            if not _all_numeric(types):
                return None
            l_ref = _number_ref(left, types[0], types[1], arith=False)
            r_ref = _number_ref(right, types[1], types[0], arith=False)
            if "float" not in types:
                # Exact integers: no NaN, and the epsilon of == cannot matter.
                return [_set(result, ast.Compare(l_ref, [_STRING_ORDER[op]()], [r_ref]))]
            expr: ast.expr
            if op in ("==", "!="):
                diff = ast.BinOp(l_ref, ast.Sub(), r_ref)
                eps = runtime.EPSILON
                expr = ast.Compare(_const(-eps), [ast.LtE(), ast.LtE()], [diff, _const(eps)])
                if op == "!=":
                    expr = _not(expr)
            else:
                expr = _not(ast.Compare(l_ref, [_NEGATED_ORDER[op]()], [r_ref]))
            return [_set(result, expr)]

        self._dispatch((left, right), ("int", "float", "str", "bool"), build, slow)

    def _ternary(self, node: Ternary) -> _Val:
        result = self._temp()
        condition = self._expr(node.condition)
        test: ast.expr
        if condition.kind in (_BOOL, _FLOAT):
            test = condition.ref()
        elif condition.kind == _INT and -_M <= condition.value <= _M:
            test = _const(condition.value != 0)
        else:
            flag = self._temp()

            def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
                return [_set(flag, condition.ref())] if types[0] != "str" else None

            def slow() -> list[ast.stmt]:
                return [_set(flag, _call("_ternary_test", condition.ref()))]

            self._dispatch((condition,), ("int", "float", "bool"), build, slow)
            test = _load(flag)
            self._free.append(flag)
        self._release(condition)
        then_block: list[ast.stmt] = []
        else_block: list[ast.stmt] = []
        with self._conditional(), self._block(then_block):
            then = self._expr(node.then)
        with self._conditional(), self._block(else_block):
            otherwise = self._expr(node.otherwise)
        if then.kind != otherwise.kind:
            with self._block(then_block):
                then = self._materialize(then)
            with self._block(else_block):
                otherwise = self._materialize(otherwise)
        kind = then.kind if then.kind == otherwise.kind and then.kind != _INT else _ANY
        empty = then.may_be_empty or otherwise.may_be_empty
        then_block.append(_set(result, then.ref()))
        else_block.append(_set(result, otherwise.ref()))
        self._release(then, otherwise)
        self._emit(ast.If(test, then_block, else_block))
        return _Val(kind, result, may_be_empty=empty)

    # -- assignments -------------------------------------------------------------------------

    def _assignment(self, node: Assign) -> str | None:
        """Emit the assignment; return the local variable of the entry (None: not a name)."""
        op = node.op
        target = node.target
        if not isinstance(target, Name):
            self._emit(ast.Expr(_call("_not_assignable", _const(op))))
            return None
        key = target.key
        entry = self._entry_name(key)
        if self._bound.get(key) != _ALWAYS:
            if op == ":=":
                self._emit(*self._lookup(entry, key, "_create", ()))
            else:
                self._emit(*self._lookup(entry, key, "_existing", (_const(op),)))
            self._bound[key] = _ALWAYS
        counter = self._counter_update(node, key)
        if counter is not None:
            self._counter(entry, key, *counter, node)
            return entry
        self._assign_value(entry, key, op, node.value)
        return entry

    def _assign_value(self, entry: str, key: str, op: str, value_node: Expr) -> None:
        value = self._expr(value_node)
        if op in _COMPOUND_OPS:
            self._compound(entry, key, op, value)
        else:
            self._store(entry, key, op, value)
        self._release(value)

    def _counter_update(self, node: Assign, key: str) -> tuple[str, int, bool] | None:
        """(operator, literal, literal first) for ``k := k + 3``, ``k = 2 * k``, ``k += 1``..."""
        if not self._inline:
            return None
        value = node.value
        if node.op in _COMPOUND_OPS:
            if isinstance(value, Literal) and type(value.value) is int:
                return _COMPOUND_OPS[node.op], value.value, False
            return None
        if not isinstance(value, Binary) or value.op not in ("+", "-", "*"):
            return None
        for name, literal, first in (
            (value.left, value.right, False),
            (value.right, value.left, True),
        ):
            if (
                isinstance(name, Name)
                and name.key == key
                and isinstance(literal, Literal)
                and type(literal.value) is int
            ):
                return value.op, literal.value, first
        return None

    def _counter(
        self, entry: str, key: str, op: str, number: int, first: bool, node: Assign
    ) -> None:
        """``k := k OP n`` on an int or float entry, without the generic machinery.

        Same result as the generic code: the double arithmetic of BT.CPP is exact here, and
        the double converts back to the int entry exactly.
        """
        if op == "/" or not -_M <= number <= _M:
            self._assign_value(entry, key, node.op, node.value)
            return
        current = _load("_tc")
        literal = _const(number)
        exact: ast.expr = (
            ast.BinOp(literal, _ARITH_OPS[op](), current)
            if first
            else ast.BinOp(current, _ARITH_OPS[op](), literal)
        )
        small_enough = abs(number) <= 2**52 if op != "*" else abs(number) <= 2**22
        int_tests = [
            _type_is(_load("_tc"), "int"),
            ast.Compare(_load("_tc"), [ast.GtE()], [_const(-_SMALL)]),
            ast.Compare(_load("_tc"), [ast.LtE()], [_const(_SMALL)]),
        ]
        if not small_enough:
            exact = ast.NamedExpr(ast.Name("_i", ast.Store()), exact)
            int_tests.append(_in_range(exact, -_M, _M))
            exact = _load("_i")
        as_float = _const(float(number))
        float_value = (
            ast.BinOp(as_float, _ARITH_OPS[op](), _load("_tc"))
            if first
            else ast.BinOp(_load("_tc"), _ARITH_OPS[op](), as_float)
        )
        generic: list[ast.stmt] = []
        with self._conditional(), self._block(generic):
            self._assign_value(entry, key, node.op, node.value)
        float_tests = [_type_is(_load("_tc"), "float")]
        if not key.startswith("@") and node.op not in _COMPOUND_OPS and not self._no_enums:
            # The right side reads the key: a scripting enum of that name wins over the entry.
            self._enum_checks = True
            not_enum = _not(
                ast.BoolOp(
                    ast.And(),
                    [_load("enums"), ast.Compare(_const(key), [ast.In()], [_load("enums")])],
                )
            )
            int_tests.append(not_enum)
            float_tests.append(not_enum)
        self._emit(
            _set("_tc", _attr(entry, "value")),
            ast.If(
                _and(int_tests),
                [_set_attr(entry, "value", exact), _bump(entry)],
                [
                    ast.If(
                        _and(float_tests),
                        [_set_attr(entry, "value", float_value), _bump(entry)],
                        generic,
                    )
                ],
            ),
        )

    def _store(self, entry: str, key: str, op: str, value: _Val) -> None:
        def slow() -> list[ast.stmt]:
            call = _call(
                "_assign", _load(entry), value.ref(), _const(key), _const(op), _load("enums")
            )
            return [ast.Expr(call)]

        value = self._materialize(value)  # a comparison result is stored as 1.0 / 0.0
        if not self._inline:
            self._emit(*slow())
            return
        overwrite = [_set_attr(entry, "value", value.ref()), _bump(entry)]
        as_int = ast.NamedExpr(ast.Name("_i", ast.Store()), _call("_int", value.ref()))
        int_from_float = [
            ast.Compare(_const(-_D63), [ast.LtE(), ast.Lt()], [value.ref(), _const(_D63)]),
            ast.Compare(value.ref(), [ast.Eq()], [as_int]),
        ]
        int_store = [_set_attr(entry, "value", _load("_i")), _bump(entry)]
        if value.kind == _FLOAT:
            self._emit(_set("_tc", _call("type", _attr(entry, "value"))))
            int_case = ast.If(
                _and([_is(_load("_tc"), _load("int")), *int_from_float]), int_store, slow()
            )
            self._emit(ast.If(_is(_load("_tc"), _load("float")), overwrite, [int_case]))
        elif value.kind in (_STR, _INT):
            type_name = "str" if value.kind == _STR else "int"
            self._emit(ast.If(_type_is(_attr(entry, "value"), type_name), overwrite, slow()))
        else:
            self._emit(_set("_tc", _call("type", _attr(entry, "value"))))
            tests = [_is(_load("_tc"), _call("type", value.ref()))]
            if value.may_be_empty:
                tests.append(ast.Compare(_attr(entry, "value"), [ast.IsNot()], [_load("_EMPTY")]))
            int_tests = [
                _is(_load("_tc"), _load("int")),
                _type_is(value.ref(), "float"),
                *int_from_float,
            ]
            int_case = ast.If(_and(int_tests), int_store, slow())
            self._emit(ast.If(_and(tests), overwrite, [int_case]))
        self._release(value)

    def _compound(self, entry: str, key: str, op: str, value: _Val) -> None:
        def slow() -> list[ast.stmt]:
            call = _call(
                "_compound", _load(entry), value.ref(), _const(key), _const(op), _load("enums")
            )
            return [ast.Expr(call)]

        arith = _COMPOUND_OPS[op]
        current = _Val(_ANY, "_tc")

        def build(types: tuple[str, ...]) -> list[ast.stmt] | None:
            if types[0] != "float" or not _all_numeric(types):
                return None
            number = _number_ref(value, types[1], "float", arith=True)
            computed = ast.BinOp(_attr(entry, "value"), _ARITH_OPS[arith](), number)
            fast: list[ast.stmt] = [_set_attr(entry, "value", computed), _bump(entry)]
            if arith == "/" and not (value.name is None and value.value):
                fast = [
                    ast.Try(
                        fast, [ast.ExceptHandler(_load("_ZeroDivisionError"), None, slow())], [], []
                    )
                ]
            return fast

        if self._inline:
            self._emit(_set("_tc", _attr(entry, "value")))
        self._dispatch((current, value), ("float",), build, slow)


def _short(source: str) -> str:
    text = " ".join(source.split())
    return text if len(text) <= 60 else text[:57] + "..."


def _compile_module(program: Program, filename: str, *, offset_lines: bool) -> CodeType:
    size = sum(1 for statement in program.statements for _ in iter_nodes(statement))
    compiler = _Compiler(program, inline=size <= INLINE_LIMIT, offset_lines=offset_lines)
    return compile(compiler.compile(), filename, "exec", dont_inherit=True)


def offset_code(program: Program) -> CodeType | None:
    """The code of ``program``'s function compiled again with every instruction at line
    ``offset + 1``, ``offset`` being the script offset of the operator or name it belongs to.

    For Python 3.10, whose code objects keep lines but no columns: the same AST compiles to
    the same instructions, so an instruction offset of the real function maps, through this
    code's line table, to the script offset. ``None`` if it cannot be compiled.
    """
    try:
        module = _compile_module(program, "<aiobt script offsets>", offset_lines=True)
    except (RecursionError, SyntaxError, MemoryError, ValueError):
        return None
    for constant in module.co_consts:
        if isinstance(constant, CodeType) and constant.co_name == _FUNCTION_NAME:
            return constant
    return None


def compile_program(program: Program) -> Callable[..., Any]:
    """The Python function that evaluates ``program``: ``fn(bb, enums=None) -> value``.

    Raises:
        ScriptSyntaxError: the script is too large or complex for Python to compile.
    """
    filename = _names.take()
    # Large scripts build hundreds of thousands of AST nodes: the cyclic GC would rescan them
    # over and over while they are built, for nothing (they hold no cycles).
    collecting = gc.isenabled()
    gc.disable()
    try:
        code = _compile_module(program, filename, offset_lines=False)
    except (RecursionError, SyntaxError, MemoryError, ValueError) as exc:
        _names.give_back(filename)
        raise ScriptSyntaxError(
            f"Script too complex to compile ({type(exc).__name__}: {exc})", program.source, 0
        ) from None
    finally:
        if collecting:
            gc.enable()
    namespace: dict[str, Any] = {"__builtins__": {}, **_HELPERS}
    exec(code, namespace)  # the code object built from our AST, never from user text
    # Popped, not read: the namespace is the function's globals, and a reference back from
    # it would be a cycle that only the cyclic GC frees.
    function = namespace.pop(_FUNCTION_NAME)
    function.__name__ = function.__qualname__ = f"<aiobt script {_short(program.source)!r}>"
    lines = program.source.splitlines(keepends=True) or [""]
    linecache.cache[filename] = (len(program.source), None, lines, filename)
    # Scripts re-parsed at run time (code read from the blackboard) must not pile up here.
    # Tied to the code object, not the function: a traceback still showing a frame of this
    # script keeps the code, and with it these lines and this name.
    weakref.finalize(function.__code__, _names.release, filename)
    return function  # type: ignore[no-any-return]
