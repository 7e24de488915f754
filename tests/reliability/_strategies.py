"""Hypothesis strategies: scripts (token soup and grammar-shaped) and XML documents (valid
trees of built-in nodes with random attributes, and corruptions of them)."""

from __future__ import annotations

__all__ = (
    "SCRIPT_ENUMS",
    "corrupted_documents",
    "grammar_scripts",
    "script_blackboard",
    "token_soup",
    "tree_documents",
)

from collections.abc import Callable
from xml.sax.saxutils import quoteattr

from hypothesis import strategies as st

import aiobt
from aiobt import Blackboard
from aiobt.factory import NodeManifest
from aiobt.ports import PortDirection, PortInfo
from aiobt.status import NodeType
from aiobt.xml.builder import CONDITION_ATTRIBUTES

# --------------------------------------------------------------------------------------------
# Scripts

#: The scripting enums every fuzzed script runs with.
SCRIPT_ENUMS = {"RED": 1, "GREEN": 2, "BIG": 2**62}

_NAMES = ["a", "b", "s", "flag", "big", "neg", "typed", "empty", "unknown", "@g", "RED", "GREEN"]
_NUMBERS = [
    "0",
    "1",
    "2",
    "3.5",
    "0.0",
    "1e3",
    "1e308",
    "1e309",
    "0x1F",
    "0xFFFFFFFFFFFFFFFF",
    "9223372036854775807",
    "9223372036854775808",
    "4611686018427387904",
    "65.",
    "3e",
    "3foo",
    "0x",
]
_STRINGS = ["''", "'abc'", '"dq"', "'1.5'", "'true'", "'RED'", "'", '"']
_OPERATORS = [
    *("+", "-", "*", "/", "&", "|", "^", "~", "!", "<", ">", "=", "?", ":", "(", ")", ";"),
    *("..", "&&", "||", "==", "!=", "<=", ">=", ":=", "+=", "-=", "*=", "/="),
]
_GARBAGE = ["%", "#", "$", "`", "\\", "{", "}", "[", "]", ",", ".", "\u00e9", "\x00", "\ufeff"]
_SEPARATORS = ["", " ", "  ", "\n", "\t", "\r\n"]

_TOKENS: st.SearchStrategy[str] = st.one_of(
    st.sampled_from([*_NAMES, "true", "false"]),
    st.sampled_from(_NUMBERS),
    st.sampled_from(_STRINGS),
    st.sampled_from(_OPERATORS),
    st.sampled_from(_GARBAGE),
    st.tuples(st.sampled_from("aZ_@"), st.text(st.sampled_from("bY_9"), max_size=3)).map("".join),
    st.integers(-(2**70), 2**70).map(str),
    st.floats(allow_nan=False).map(repr),
)


@st.composite
def token_soup(draw: st.DrawFn) -> str:
    """Tokens of the language in any order, joined by random (possibly no) whitespace, or
    once in a while arbitrary text."""
    if draw(st.integers(0, 9)) == 0:
        return draw(st.text(max_size=40))
    tokens = draw(st.lists(_TOKENS, min_size=0, max_size=30))
    parts: list[str] = []
    for token in tokens:
        parts.append(token)
        parts.append(draw(st.sampled_from(_SEPARATORS)))
    return "".join(parts)


_INT64 = 2**63 - 1
_ATOMS: st.SearchStrategy[str] = st.one_of(
    st.sampled_from(_NAMES),
    st.sampled_from(["true", "false"]),
    st.sampled_from(["0", "1", "2", "3.5", "0.0", "1e3", "1e308", "0x1F", str(_INT64), "0x7FFF"]),
    st.sampled_from(["''", "'abc'", '"dq"', "'1.5'", "'true'", "'12'"]),
    st.integers(0, _INT64).map(str),  # a literal has no sign: "-5" is unary minus
    st.floats(min_value=0, allow_nan=False, allow_infinity=False).map(repr),
)
_BINARY = ["+", "-", "*", "/", "&", "|", "^", "..", "&&", "||"]
_COMPARE = ["==", "!=", "<", ">", "<=", ">="]
_ASSIGN = [":=", "=", "+=", "-=", "*=", "/="]
_TARGETS = ["a", "b", "s", "flag", "big", "typed", "empty", "fresh", "@g", "@fresh", "RED"]


def _expression(draw: st.DrawFn, depth: int) -> str:
    if depth >= 6 or draw(st.integers(0, 2)) == 0:
        return draw(_ATOMS)
    kind = draw(st.integers(0, 6))

    def sub() -> str:
        return _expression(draw, depth + 1)

    if kind == 0:
        return f"({sub()})"
    if kind == 1:
        return f"{draw(st.sampled_from(['-', '!', '~']))}{sub()}"
    if kind == 2:
        return f"{sub()} {draw(st.sampled_from(_BINARY))} {sub()}"
    if kind == 3:
        rest = "".join(
            f" {draw(st.sampled_from(_COMPARE))} {sub()}" for _ in range(draw(st.integers(1, 3)))
        )
        return f"{sub()}{rest}"
    # Below the top, assignments and ternaries are parenthesised: they bind loosest.
    if kind == 4:
        text = f"{sub()} ? {sub()} : {sub()}"
        return text if depth == 0 else f"({text})"
    if kind == 5:
        text = f"{draw(st.sampled_from(_TARGETS))} {draw(st.sampled_from(_ASSIGN))} {sub()}"
        return text if depth == 0 else f"({text})"
    return f"({sub()} {draw(st.sampled_from(_BINARY + _COMPARE))} {sub()})"


@st.composite
def grammar_scripts(draw: st.DrawFn, max_statements: int = 4) -> str:
    """Statements that follow the grammar (each may still fail at run time)."""
    statements = [_expression(draw, 0) for _ in range(draw(st.integers(1, max_statements)))]
    return draw(st.sampled_from(["; ", ";", ";\n"])).join(statements) + draw(
        st.sampled_from(["", ";", " ; "])
    )


def script_blackboard() -> Blackboard:
    """A blackboard with an entry of each kind the scripts name."""
    bb = Blackboard.create()
    bb.set("a", 1)
    bb.set("b", 2.5)
    bb.set("s", "text")
    bb.set("flag", True)
    bb.set("big", 2**62)
    bb.set("neg", -3)
    bb.set("g", "root")
    bb.create_entry("typed", int)
    bb.set("typed", 7)
    bb.create_entry("empty")
    return bb


# --------------------------------------------------------------------------------------------
# XML documents

_MANIFESTS: dict[str, NodeManifest] = dict(aiobt.BehaviorTreeFactory().manifests)
_CONTROLS = sorted(k for k, m in _MANIFESTS.items() if m.node_type is NodeType.CONTROL)
_DECORATORS = sorted(k for k, m in _MANIFESTS.items() if m.node_type is NodeType.DECORATOR)
_LEAVES = sorted(
    k for k, m in _MANIFESTS.items() if m.node_type in (NodeType.ACTION, NodeType.CONDITION)
)
_EXPLICIT_TAG = {
    NodeType.CONTROL: "Control",
    NodeType.DECORATOR: "Decorator",
    NodeType.ACTION: "Action",
    NodeType.CONDITION: "Condition",
}
_KEYS = ["a", "b", "s", "q", "x", "@g", "value", "out"]
_POINTERS = st.sampled_from([f"{{{k}}}" for k in _KEYS] + ["{}", "{=}", "{a", "{ a }"])
_JUNK = st.one_of(
    st.sampled_from(["", " ", "x", "-1", "1.5", "nan", "inf", "1e400", "99999999999999999999"]),
    st.text(st.sampled_from("ab1 -.;:{}@'\"<>&\t\n\u00e9\u4e2d\U0001f600"), max_size=6),
)
_STATUS_NAMES = st.sampled_from(["SUCCESS", "FAILURE", "SKIPPED", "RUNNING", "IDLE", "success"])
_BOOLS = st.sampled_from(["true", "false", "True", "FALSE", "1", "0", "yes"])


def _mostly(
    draw: st.DrawFn, good: st.SearchStrategy[str], bad: st.SearchStrategy[str], odds: int = 10
) -> str:
    """``bad`` once in ``odds`` draws, ``good`` otherwise: most documents should load.
    (A draw, not ``flatmap``: generation speed decides how many examples fit in CI.)"""
    return draw(bad) if draw(st.integers(1, odds)) == 1 else draw(good)


_BAD_VALUES = st.one_of(_POINTERS, _JUNK)
_SOUP = token_soup()


def _small_script(draw: st.DrawFn) -> str:
    if draw(st.integers(1, 8)) == 1:
        return draw(_SOUP)
    count = draw(st.integers(1, 2))
    return "; ".join(_expression(draw, 2) for _ in range(count))


def _int_values(low: int, high: int) -> Callable[[st.DrawFn], str]:
    good = st.integers(low, high).map(str)
    return lambda draw: _mostly(draw, good, _BAD_VALUES)


def _named_values(values: st.SearchStrategy[str]) -> Callable[[st.DrawFn], str]:
    return lambda draw: _mostly(draw, values, _BAD_VALUES)


_QUEUES = st.one_of(
    st.sampled_from(["1;2;3", "", "a;b", "1.5;2", "true;false", ";", "1"]), _POINTERS
)
_VARIABLES = st.one_of(_POINTERS, st.sampled_from(["1", "RED", "a"]))
_CASES = st.sampled_from(["1", "2", "RED", "a", "", "{a}"])
_KEY_NAMES = st.sampled_from(_KEYS)
_GENERIC: st.SearchStrategy[str] = st.one_of(
    _POINTERS, _KEY_NAMES, _BOOLS, st.integers(-3, 5).map(str), _JUNK
)

#: Value makers for the ports whose meaning matters; the others take `_GENERIC`.
_PORT_VALUES: dict[str, Callable[[st.DrawFn], str]] = {
    "msec": _int_values(-1, 15),
    "delay_msec": _int_values(-1, 15),
    "num_cycles": _int_values(-2, 4),
    "num_attempts": _int_values(-2, 4),
    "success_count": _int_values(-3, 4),
    "failure_count": _int_values(-3, 4),
    "max_failures": _int_values(-3, 4),
    "code": _small_script,
    "if": _small_script,
    "else": _named_values(_STATUS_NAMES),
    "if_empty": _named_values(_STATUS_NAMES),
    "then_skip": _named_values(_BOOLS),
    "catch_on_halt": _named_values(_BOOLS),
    "queue": lambda draw: draw(_QUEUES),
    "variable": lambda draw: draw(_VARIABLES),
}


def _port_value(draw: st.DrawFn, port: PortInfo) -> str:
    if port.name.startswith("case_"):
        return draw(_CASES)
    make = _PORT_VALUES.get(port.name)
    if make is not None:
        return make(draw)
    if port.direction is PortDirection.OUTPUT or port.name in ("output_key", "key", "entry"):
        return _mostly(draw, _POINTERS, _KEY_NAMES)
    return draw(_GENERIC)


_CONDITION_NAMES = st.sampled_from(sorted(CONDITION_ATTRIBUTES))
_INSTANCE_NAMES = st.sampled_from(["n", "a b", "é", "x/y", "1", "", "Main"])


def _attributes(draw: st.DrawFn, manifest: NodeManifest | None) -> list[tuple[str, str]]:
    result: list[tuple[str, str]] = []
    if manifest is not None:
        for port in manifest.ports:
            # Mostly given (a missing required port is an error), sometimes left out.
            if draw(st.integers(0, 19)) > 0:
                result.append((port.name, _port_value(draw, port)))  # noqa: PERF401 - draws
    # One draw for the optional extras (fewer draws, faster generation); 0 = none of them.
    extras = draw(st.integers(0, 79))
    if extras % 4 == 1:
        name = draw(_CONDITION_NAMES)
        result.append((name, _small_script(draw)))
    if extras // 4 % 4 == 1:
        result.append(("name", draw(_INSTANCE_NAMES)))
    if extras == 79:  # an undeclared port or attribute
        result.append((draw(st.sampled_from(["bogus", "_bogus", "msec", "x-y"])), "1"))
    return result


def _render(tag: str, attributes: list[tuple[str, str]], inner: str) -> str:
    first: dict[str, str] = {}
    for key, value in attributes:
        first.setdefault(key, value)  # XML allows each attribute once
    text = "".join(f" {key}={quoteattr(value)}" for key, value in first.items())
    return f"<{tag}{text}>{inner}</{tag}>" if inner else f"<{tag}{text}/>"


def _open_tag(draw: st.DrawFn, node_id: str) -> tuple[str, list[tuple[str, str]]]:
    """The element name and leading attributes: compact ``<Sequence>`` or explicit
    ``<Control ID="Sequence">``."""
    manifest = _MANIFESTS[node_id]
    if draw(st.integers(0, 4)) == 0:
        return _EXPLICIT_TAG[manifest.node_type], [("ID", node_id)]
    return node_id, []


def _node(draw: st.DrawFn, depth: int, budget: list[int], callees: list[str]) -> str:
    """One node and its children; SubTrees name one of ``callees`` (the trees defined after
    this one, so that most documents have no cycle), or, rarely, any name at all."""
    budget[0] -= 1
    kind = draw(st.integers(0, 9)) if depth < 5 and budget[0] > 0 else 9
    if kind <= 2:  # a control node with 1 to 4 children
        node_id = draw(st.sampled_from(_CONTROLS))
        count = draw(st.integers(2 if node_id == "TryCatch" else 1, 4))
        inner = "".join(_node(draw, depth + 1, budget, callees) for _ in range(count))
    elif kind <= 4:
        node_id = draw(st.sampled_from(_DECORATORS))
        inner = _node(draw, depth + 1, budget, callees)
    elif kind == 5 and callees:
        subtree = _mostly(draw, st.sampled_from(callees), st.sampled_from(["T0", "Unknown"]))
        attributes: list[tuple[str, str]] = [("ID", subtree)]
        if draw(st.booleans()):
            attributes.append(("_autoremap", draw(_BOOLS)))
        for port in draw(st.lists(st.sampled_from(["x", "q", "value"]), max_size=2)):
            attributes.append((port, draw(_BAD_VALUES)))  # noqa: PERF401 - draws
        attributes += _attributes(draw, None)
        return _render("SubTree", attributes, "")
    else:
        node_id = draw(st.sampled_from(_LEAVES))
        inner = ""
    tag, head = _open_tag(draw, node_id)
    return _render(tag, head + _attributes(draw, _MANIFESTS[node_id]), inner)


_SUBTREE_MODEL = (
    '<TreeNodesModel><SubTree ID="{id}"><input_port name="x" default="1"/>'
    '<output_port name="value"/></SubTree></TreeNodesModel>'
)


@st.composite
def tree_documents(draw: st.DrawFn) -> str:
    """A document of 1 to 3 trees made of built-in nodes with random attributes; SubTrees
    may name any tree (themselves too: a cycle) or none that exists."""
    count = draw(st.integers(1, 3))
    ids = [f"T{i}" for i in range(count)]
    trees: list[str] = []
    for index, tree_id in enumerate(ids):
        budget = [draw(st.integers(1, 14))]
        body = _node(draw, 1, budget, ids[index + 1 :])
        trees.append(f'<BehaviorTree ID="{tree_id}">{body}</BehaviorTree>')
    models = _SUBTREE_MODEL.format(id=draw(st.sampled_from(ids))) if draw(st.booleans()) else ""
    main = ' main_tree_to_execute="T0"' if count > 1 or draw(st.booleans()) else ""
    return f'<root BTCPP_format="4"{main}>{"".join(trees)}{models}</root>'


_INSERTS: st.SearchStrategy[bytes] = st.one_of(
    st.sampled_from(
        [
            b"<",
            b">",
            b"/>",
            b"</",
            b'"',
            b"'",
            b"&",
            b"&amp;",
            b"&#0;",
            b"&#x10FFFF;",
            b"&lol;",
            b"=",
            b"{",
            b"}",
            b"\x00",
            b"\xff",
            b"\xc3",
            b"<!--",
            b"-->",
            b"<![CDATA[",
            b"]]>",
            b"<?pi?>",
            b"<!DOCTYPE root>",
            b'<!ENTITY x SYSTEM "file:///etc/passwd">',
            b"<Sequence>",
            b"</Sequence>",
            b"<AlwaysSuccess/>",
            b'<SubTree ID="T0"/>',
            b'<include path="../x.xml"/>',
            b'<include path="/etc/passwd"/>',
            b' ID="Sequence"',
            b' _skipIf="a ="',
            b' msec="1"',
            b"<BehaviorTree>",
            b'BTCPP_format="3"',
        ]
    ),
    st.binary(min_size=1, max_size=6),
)


@st.composite
def corrupted_documents(draw: st.DrawFn) -> str:
    """A valid document, then byte flips, truncations, insertions, deletions, duplications;
    decoded back to text in one of several ways (lone surrogates included)."""
    data = bytearray(draw(tree_documents()).encode("utf-8"))
    for _ in range(draw(st.integers(1, 5))):
        position = draw(st.integers(0, len(data)))
        action = draw(st.sampled_from(["flip", "truncate", "insert", "delete", "duplicate"]))
        if action == "flip" and position < len(data):
            data[position] ^= 1 << draw(st.integers(0, 7))
        elif action == "truncate":
            del data[position:]
        elif action == "insert":
            data[position:position] = draw(_INSERTS)
        elif action == "delete":
            del data[position : position + draw(st.integers(1, 12))]
        elif action == "duplicate":
            end = min(len(data), position + draw(st.integers(1, 40)))
            data[position:position] = data[position:end]
    errors = draw(st.sampled_from(["replace", "surrogateescape", "ignore", "latin-1"]))
    if errors == "latin-1":
        return bytes(data).decode("latin-1")
    return bytes(data).decode("utf-8", errors=errors)
