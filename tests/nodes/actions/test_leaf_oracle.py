"""Differential tests: the same XML on aiobt and on BehaviorTree.CPP 4.8.2 (behaviortreepy).

Script, ScriptCondition, SetBlackboard, UnsetBlackboard and WasEntryUpdated trees are ticked
on both engines; statuses (or the fact of an error) and every root blackboard entry (kind and
value) are compared. Where 4.8.2 differs from 4.10, or aiobt differs on purpose, the case
carries aiobt's expected result and the reason, and the oracle's own result is pinned too,
so a new oracle release that changes it is noticed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import pytest

import aiobt
from aiobt import Blackboard
from aiobt.blackboard import EMPTY

# The anyio marker at collection time lets pytest combine backends with parametrize.
pytestmark = [pytest.mark.anyio, pytest.mark.oracle]

#: A blackboard snapshot: key -> (kind, value); kind is "int", "double", "string", "empty".
Snapshot = dict[str, tuple[str, object]]
#: What one run gave: one status name per tick, or "error" (and the run stopped there).
Outcome = tuple[list[str], Snapshot]

_DOUBLE_TEXT = re.compile(r"-?(\d+\.\d{6}|inf|nan)\Z")


@dataclass(frozen=True)
class Case:
    id: str
    body: str
    ticks: int = 1
    initial: dict[str, object] = field(default_factory=dict)
    #: When aiobt differs from 4.8.2: aiobt's outcome, the oracle's, and why.
    aiobt: Outcome | None = None
    oracle: Outcome | None = None
    reason: str = ""


def _xml(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def _kind(value: object) -> tuple[str, object]:
    if value is EMPTY:
        return ("empty", None)
    if isinstance(value, str):
        return ("string", value)
    if isinstance(value, float):
        return ("double", value)
    if isinstance(value, int):
        return ("int", int(value))
    return (type(value).__name__, value)


async def run_aiobt(case: Case) -> Outcome:
    bb = Blackboard.create()
    for key, value in case.initial.items():
        bb.set(key, value)
    statuses: list[str] = []
    try:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(_xml(case.body), bb)
    except aiobt.BehaviorTreeError:
        return ["load-error"], {}
    async with tree:
        try:
            for _ in range(case.ticks):
                status = await tree.tick_exactly_once()
                statuses.append(status.name)
        except aiobt.NodeExecutionError:
            statuses.append("error")
    snapshot: Snapshot = {}
    for key in bb.get_keys():
        entry = bb.get_entry(key)
        assert entry is not None
        snapshot[key] = _kind(entry.value)
    return statuses, snapshot


def _oracle_kind(bb: Any, key: str) -> tuple[str, object]:
    try:
        text = bb.get_string(key)
    except Exception as exc:
        if "hasn't been initialized" in str(exc):
            return ("empty", None)
        raise
    try:
        bb.get_bool(key)
    except Exception as exc:
        if "std::string" in str(exc):
            return ("string", text)
    if _DOUBLE_TEXT.match(text):
        return ("double", bb.get_double(key))
    return ("int", bb.get_int(key))


def run_oracle(bt: Any, case: Case) -> Outcome:
    bb = bt.Blackboard.create()
    for key, value in case.initial.items():
        if isinstance(value, str):
            bb.set_string(key, value)
        elif isinstance(value, float):
            bb.set_double(key, value)
        else:
            assert isinstance(value, int)
            bb.set_int(key, value)
    statuses: list[str] = []
    try:
        tree = bt.BehaviorTreeFactory().create_tree_from_text(_xml(case.body), bb)
    except Exception:
        return ["load-error"], {}
    try:
        for _ in range(case.ticks):
            status = tree.tick_exactly_once()
            statuses.append(status.name)
    except Exception:
        statuses.append("error")
    return statuses, {key: _oracle_kind(bb, key) for key in bb.get_keys()}


def _same(a: Outcome, b: Outcome) -> bool:
    if a[0] != b[0] or a[1].keys() != b[1].keys():
        return False
    for key, (kind, value) in a[1].items():
        other_kind, other = b[1][key]
        if kind != other_kind:
            return False
        if isinstance(value, float) and isinstance(other, float):
            if not (value == other or (math.isnan(value) and math.isnan(other))):
                return False
        elif value != other:
            return False
    return True


S, F, E = "SUCCESS", "FAILURE", "error"

CASES = [
    # -- Script ---------------------------------------------------------------------------
    Case("script-assigns", "<Script code=\"a := 5; b := a + 1; s := 'x'\"/>"),
    Case("script-empty-code", '<Script code=""/>'),
    Case("script-blank-code", '<Script code="   "/>'),
    Case("script-syntax-error", '<Script code="a := (1"/>'),
    Case(
        "script-statements-without-separator",
        '<Script code="a := 1 b := 2"/>',
        aiobt=([S], {"a": ("int", 1), "b": ("int", 2)}),
        oracle=(["load-error"], {}),
        reason="4.10 accepts statements without ';' (4.8.2: expected ';')",
    ),
    Case("script-missing-code", "<Script/>"),
    Case("script-runtime-error", '<Script code="b := a + 1"/>'),
    Case("script-from-blackboard", '<Script code="{prog}"/>', initial={"prog": "z := 9"}),
    Case("script-from-missing-entry", '<Script code="{prog}"/>'),
    Case("script-from-empty-text", '<Script code="{prog}"/>', initial={"prog": ""}),
    Case(
        "script-counter",
        '<Sequence><Script code="n := 0"/><Script code="n += 1"/></Sequence>',
        ticks=3,
    ),
    # -- ScriptCondition ------------------------------------------------------------------
    Case("condition-true", '<ScriptCondition code="a == 5"/>', initial={"a": 5}),
    Case("condition-false", '<ScriptCondition code="a &gt; 5"/>', initial={"a": 5}),
    Case("condition-int-1", '<ScriptCondition code="1"/>'),
    Case("condition-int-0", '<ScriptCondition code="0"/>'),
    Case("condition-int-2", '<ScriptCondition code="2"/>'),
    Case("condition-string", "<ScriptCondition code=\"'true'\"/>"),
    Case("condition-from-blackboard", '<ScriptCondition code="{c}"/>', initial={"c": "1 > 0"}),
    Case("condition-int-entry-as-code", '<ScriptCondition code="{c}"/>', initial={"c": 1}),
    Case("condition-missing-code", "<ScriptCondition/>"),
    Case("condition-blank-code", '<ScriptCondition code="   "/>'),
    Case(
        "condition-empty-code",
        '<ScriptCondition code=""/>',
        aiobt=(["load-error"], {}),
        oracle=([E], {}),
        reason='aiobt refuses code="" at load; BT.CPP fails each tick (bad_function_call)',
    ),
    # -- SetBlackboard --------------------------------------------------------------------
    Case("set-literal", '<SetBlackboard value="42" output_key="k"/>'),
    Case(
        "set-literal-is-a-string",
        '<Sequence><SetBlackboard value="42" output_key="k"/><Script code="r := k + 1"/>'
        "</Sequence>",
    ),
    Case(
        "set-literal-locks-string-type",
        '<Sequence><SetBlackboard value="42" output_key="k"/><Script code="k := 6"/></Sequence>',
    ),
    Case(
        "set-copy-keeps-type",
        '<Sequence><Script code="a := 5"/><SetBlackboard value="{a}" output_key="b"/>'
        '<Script code="r := b + 1"/></Sequence>',
    ),
    Case("set-copy-double", '<SetBlackboard value="{y}" output_key="x"/>', initial={"y": 1.5}),
    Case("set-copy-unwritten", '<SetBlackboard value="{y}" output_key="x"/>'),
    Case("set-copy-spaces", '<SetBlackboard value=" {y} " output_key="x"/>', initial={"y": 3}),
    Case(
        "set-into-typed-int",
        '<Sequence><SetBlackboard value="3" output_key="n"/><Script code="r := n + 1"/>'
        '<Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat></Sequence>',
    ),
    Case(
        "set-into-typed-int-prefix",
        '<Sequence><SetBlackboard value="2.5" output_key="n"/>'
        '<Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat></Sequence>',
    ),
    Case(
        "set-into-typed-int-bad",
        '<Sequence><SetBlackboard value="abc" output_key="n"/>'
        '<Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat></Sequence>',
    ),
    Case("set-into-int-entry", '<SetBlackboard value="7" output_key="x"/>', initial={"x": 1}),
    Case("set-into-int-entry-bad", '<SetBlackboard value="abc" output_key="x"/>', initial={"x": 1}),
    Case(
        "set-copy-string-into-int",
        '<SetBlackboard value="{y}" output_key="x"/>',
        initial={"x": 1, "y": "3"},
    ),
    Case(
        "set-copy-into-generic",
        '<SetBlackboard value="{y}" output_key="x"/>',
        initial={"x": "q", "y": 3},
    ),
    Case(
        "set-output-key-from-blackboard",
        '<SetBlackboard value="5" output_key="{k}"/>',
        initial={"k": "dst"},
    ),
    Case("set-root-key", '<SetBlackboard value="5" output_key="@g"/>'),
    # No case without output_key: behaviortreepy 0.1.4 segfaults on it (its error path).
    Case(
        "set-literal-into-generic",
        '<SetBlackboard value="7" output_key="x"/>',
        initial={"x": "q"},
        aiobt=([S], {"x": ("string", "7")}),
        oracle=([S], {"x": ("empty", None)}),
        reason="BT.CPP runs the missing string converter of an untyped entry: empty value",
    ),
    # Copying onto a typed entry: a string is converted, another type is an error.
    Case(
        "set-copy-int-into-double",
        '<SetBlackboard value="{y}" output_key="x"/>',
        initial={"x": 1.0, "y": 3},
    ),
    Case(
        "set-copy-double-into-int",
        '<SetBlackboard value="{y}" output_key="x"/>',
        initial={"x": 1, "y": 2.0},
    ),
    Case(
        "set-copy-text-into-double",
        '<SetBlackboard value="{y}" output_key="x"/>',
        initial={"x": 1.5, "y": "3"},
    ),
    Case(
        "set-copy-bad-text-into-double",
        '<SetBlackboard value="{y}" output_key="x"/>',
        initial={"x": 1.5, "y": "abc"},
    ),
    Case(
        "set-literal-into-double", '<SetBlackboard value="42" output_key="x"/>', initial={"x": 1.5}
    ),
    Case(
        "set-literal-prefix-into-int",
        '<SetBlackboard value="4.5" output_key="x"/>',
        initial={"x": 1},
    ),
    Case(
        "set-copy-int-into-string-typed",
        '<Sequence><SetBlackboard value="a" output_key="k"/>'
        '<SetBlackboard value="{n}" output_key="k"/></Sequence>',
        initial={"n": 3},
    ),
    Case(
        "set-copy-text-into-string-typed",
        '<Sequence><SetBlackboard value="a" output_key="k"/>'
        '<SetBlackboard value="{n}" output_key="k"/></Sequence>',
        initial={"n": "zz"},
    ),
    # Into an entry a script made (untyped in BT.CPP too): aiobt goes by the value it holds.
    Case(
        "set-literal-into-script-int",
        '<Sequence><Script code="v := 1"/><SetBlackboard value="42" output_key="v"/></Sequence>',
        aiobt=([S], {"v": ("int", 42)}),
        oracle=([S], {"v": ("empty", None)}),
        reason="BT.CPP runs the missing string converter of an untyped entry: empty value",
    ),
    Case(
        "set-literal-into-script-double",
        '<Sequence><Script code="v := 1.5"/><SetBlackboard value="2.5" output_key="v"/></Sequence>',
        aiobt=([S], {"v": ("double", 2.5)}),
        oracle=([S], {"v": ("empty", None)}),
        reason="BT.CPP runs the missing string converter of an untyped entry: empty value",
    ),
    Case(
        "set-bad-literal-into-script-double",
        '<Sequence><Script code="v := 1.5"/><SetBlackboard value="abc" output_key="v"/></Sequence>',
        aiobt=([E], {"v": ("double", 1.5)}),
        oracle=([S], {"v": ("empty", None)}),
        reason="aiobt: Can't convert string [abc] to type [float]; BT.CPP empties the entry",
    ),
    Case(
        "set-copy-text-into-script-double",
        "<Sequence><Script code=\"x := 1.5; s := 'abc'\"/>"
        '<SetBlackboard value="{s}" output_key="x"/></Sequence>',
        aiobt=([E], {"x": ("double", 1.5), "s": ("string", "abc")}),
        oracle=([S], {"x": ("empty", None), "s": ("string", "abc")}),
        reason="aiobt: Can't convert string [abc] to type [float]; BT.CPP empties the entry",
    ),
    Case(
        "set-copy-double-into-script-int",
        '<Sequence><Script code="x := 1; y := 2.5"/>'
        '<SetBlackboard value="{y}" output_key="x"/></Sequence>',
        aiobt=([E], {"x": ("int", 1), "y": ("double", 2.5)}),
        oracle=([S], {"x": ("double", 2.5), "y": ("double", 2.5)}),
        reason="aiobt treats the entry as an int, as its scripts do (x := 2.5 fails too)",
    ),
    Case(
        "set-copy-equals",
        '<SetBlackboard value="{=}" output_key="x"/>',
        initial={"value": 3},
        aiobt=([S], {"value": ("int", 3), "x": ("int", 3)}),
        oracle=([E], {"value": ("int", 3)}),
        reason='BT.CPP looks up the key "=" for value="{=}"',
    ),
    # -- UnsetBlackboard ------------------------------------------------------------------
    Case("unset-existing", '<UnsetBlackboard key="a"/>', initial={"a": 1, "b": 2}),
    Case("unset-missing", '<UnsetBlackboard key="ghost"/>'),
    Case(
        "unset-then-read",
        '<Sequence><Script code="a := 1"/><UnsetBlackboard key="a"/><Script code="b := a"/>'
        "</Sequence>",
    ),
    Case("unset-key-from-entry", '<UnsetBlackboard key="{k}"/>', initial={"k": "a", "a": 1}),
    Case(
        "unset-no-key",
        "<UnsetBlackboard/>",
        aiobt=(["load-error"], {}),
        oracle=(["error"], {}),
        reason="a built-in without a port it cannot tick without is a load error in aiobt "
        "(docs/differences.md); BT.CPP fails the tick",
    ),
    # -- WasEntryUpdated ------------------------------------------------------------------
    Case("updated-braces", '<WasEntryUpdated entry="{a}"/>', ticks=3, initial={"a": 1}),
    Case("updated-bare", '<WasEntryUpdated entry="a"/>', ticks=3, initial={"a": 1}),
    Case("updated-declared-only", '<WasEntryUpdated entry="{a}"/>', ticks=2),
    Case("updated-missing", '<WasEntryUpdated entry="a"/>', ticks=2),
    Case(
        "updated-written-every-tick",
        '<Sequence><Script code="a := 1"/><WasEntryUpdated entry="a"/></Sequence>',
        ticks=3,
    ),
    Case(
        "updated-written-once",
        '<Sequence><Script code="a := 1"/><WasEntryUpdated entry="a"/></Sequence>',
        ticks=1,
    ),
    Case("updated-no-port", "<WasEntryUpdated/>"),
]


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


@pytest.mark.parametrize("leaf_case", CASES, ids=[c.id for c in CASES])
async def test_leaf_matches_btcpp(bt: Any, leaf_case: Case) -> None:
    case = leaf_case
    mine = await run_aiobt(case)
    theirs = run_oracle(bt, case)
    if case.aiobt is None:
        assert _same(mine, theirs), f"aiobt {mine} != BT.CPP 4.8.2 {theirs}"
    else:
        assert case.oracle is not None
        assert _same(theirs, case.oracle), f"the oracle changed: {theirs} ({case.reason})"
        assert _same(mine, case.aiobt), f"aiobt {mine} != {case.aiobt} ({case.reason})"
