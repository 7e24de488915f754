"""Cost of one script evaluation: aiobt, hand-written Python closures, and BT.CPP.

Scripts:
  inc    ``a:=a+1``                        (a holds an int)
  cond   ``a < 1000000 && b == 'x'``       (a = 0, b = 'x')
  tern   ``x := y > 3 ? 'big' : 'small'``  (y = 5)

Columns, in ns per evaluation:
  aiobt    ``script(bb, enums)`` on a blackboard holding the entries (timeit's own loop cost
           subtracted);
  bb       the same logic written by hand over the same blackboard through its public API,
           e.g. ``bb.set("a", bb.get("a") + 1)``: the closure the issue compares with;
  dict     the same logic over a plain dict, e.g. ``d["a"] = d["a"] + 1``: no scopes, no
           type lock, no sequence number, no int/double rules (a floor, not a peer);
  tree     aiobt inside a tree: a Sequence of 1000 Script (or ScriptCondition) nodes minus a
           Sequence of 1000 AlwaysSuccess, divided by 1000;
  +node    tree minus aiobt: what the node adds to the bare script;
  cond     the script as a pre/post-condition: 1000 ``<AlwaysSuccess _post="..."/>`` (the
           assignments) or ``_while="..."`` (the test) minus 1000 AlwaysSuccess, per node;
  +cond    cond minus aiobt;
  BT.CPP   the same trees in BehaviorTree.CPP 4.8.2 (behaviortreepy), when installed
           (``-`` otherwise): the node, and the condition.

Run: ``python benchmarks/bench_script.py [--json PATH]``. ``--json`` also writes the rows as
a JSON list of ``{"name", "aiobt", "peer", "peer_name", "unit", "ratio"}`` (``peer`` and
``ratio`` are null when the peer is not measured, e.g. BT.CPP without behaviortreepy).
"""

from __future__ import annotations

import argparse
import time
import timeit
from collections.abc import Callable
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import anyio
from _rows import row, write_json

import aiobt
from aiobt.script import parse_script

ROUNDS = 5  # best of ROUNDS
NODES = 1000
UNIT = "ns"

# name -> (script, the node that runs it in a tree, the condition attribute that runs it)
CASES: dict[str, tuple[str, str, str]] = {
    "inc": ("a:=a+1", "Script", "_post"),
    "cond": ("a < 1000000 && b == 'x'", "ScriptCondition", "_while"),
    "tern": ("x := y > 3 ? 'big' : 'small'", "Script", "_post"),
}


def _dict_closures(d: dict[str, Any]) -> dict[str, Callable[[], object]]:
    def inc() -> None:
        d["a"] = d["a"] + 1

    def cond() -> object:
        return d["a"] < 1000000 and d["b"] == "x"

    def tern() -> None:
        d["x"] = "big" if d["y"] > 3 else "small"

    return {"inc": inc, "cond": cond, "tern": tern}


def _blackboard_closures(bb: aiobt.Blackboard) -> dict[str, Callable[[], object]]:
    get = bb.get
    set_ = bb.set

    def inc() -> None:
        set_("a", get("a") + 1)

    def cond() -> object:
        return get("a") < 1000000 and get("b") == "x"

    def tern() -> None:
        set_("x", "big" if get("y") > 3 else "small")

    return {"inc": inc, "cond": cond, "tern": tern}


def _entries() -> dict[str, Any]:
    return {"a": 0, "b": "x", "y": 5, "x": "small"}


def _blackboard() -> aiobt.Blackboard:
    bb = aiobt.Blackboard.create()
    for key, value in _entries().items():
        bb.set(key, value)
    return bb


def _per_call_ns(stmt: str, namespace: dict[str, Any]) -> float:
    timer = timeit.Timer(stmt, globals=namespace)
    number, _ = timer.autorange()
    number *= 2
    best = min(timer.repeat(ROUNDS, number)) / number
    empty = timeit.Timer("pass")
    loop = min(empty.repeat(ROUNDS, number)) / number
    return (best - loop) * 1e9


def bench_aiobt(code: str) -> float:
    script = parse_script(code)
    enums: dict[str, int] = {}
    return _per_call_ns(
        "script(bb, enums)", {"script": script, "bb": _blackboard(), "enums": enums}
    )


def bench_dict_closure(name: str) -> float:
    function = _dict_closures(_entries())[name]
    return _per_call_ns("function()", {"function": function})


def bench_blackboard_closure(name: str) -> float:
    function = _blackboard_closures(_blackboard())[name]
    return _per_call_ns("function()", {"function": function})


def _tree_xml(node: str) -> str:
    body = f"<Sequence>{node * NODES}</Sequence>"
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def _node(code: str, kind: str) -> str:
    return f"<{kind} code={quoteattr(code)}/>"


def _condition(code: str, attribute: str) -> str:
    return f"<AlwaysSuccess {attribute}={quoteattr(code)}/>"


_EMPTY_NODE = "<AlwaysSuccess/>"


def _best_tick_seconds(tick: Callable[[], object]) -> float:
    n = 1
    while True:
        start = time.perf_counter()
        for _ in range(n):
            tick()
        if time.perf_counter() - start > 0.02:
            break
        n *= 2
    best = float("inf")
    for _ in range(ROUNDS):
        start = time.perf_counter()
        for _ in range(n):
            tick()
        best = min(best, (time.perf_counter() - start) / n)
    return best


def bench_aiobt_tree(node: str) -> float:
    """ns per node of a Sequence of ``node``, over a Sequence of AlwaysSuccess."""

    async def seconds_per_tick(xml: str) -> float:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
        bb = tree.root_blackboard()
        for key, value in _entries().items():
            bb.set(key, value)
        async with tree:
            tick = tree.tick_exactly_once

            async def ticks(n: int) -> float:
                start = time.perf_counter()
                for _ in range(n):
                    await tick()
                return time.perf_counter() - start

            n = 1
            while await ticks(n) < 0.02:
                n *= 2
            return min([await ticks(n) for _ in range(ROUNDS)]) / n

    async def main() -> float:
        scripts = await seconds_per_tick(_tree_xml(node))
        empty = await seconds_per_tick(_tree_xml(_EMPTY_NODE))
        return (scripts - empty) / NODES * 1e9

    result: float = anyio.run(main)
    return result


def bench_btcpp(node: str) -> float | None:
    """As :func:`bench_aiobt_tree` in BT.CPP; None without behaviortreepy."""
    try:
        import behaviortreepy as bt
    except ImportError:
        return None

    def seconds_per_tick(xml: str) -> float:
        tree = bt.BehaviorTreeFactory().create_tree_from_text(xml)
        bb = tree.root_blackboard()
        bb.set_int("a", 0)
        bb.set_string("b", "x")
        bb.set_int("y", 5)
        bb.set_string("x", "small")
        return _best_tick_seconds(tree.tick_once)

    scripts = seconds_per_tick(_tree_xml(node))
    empty = seconds_per_tick(_tree_xml(_EMPTY_NODE))
    return (scripts - empty) / NODES * 1e9


def _row(name: str, ours: float, peer: float | None, peer_name: str | None) -> dict[str, Any]:
    return row(name, ours, peer, peer_name if peer is not None else None, UNIT)


def _cell(value: float | None, width: int, digits: int = 1) -> str:
    return f"{value:{width}.{digits}f}" if value is not None else f"{'-':>{width}}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", type=Path, help="also write the rows as JSON to this file")
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    print("ns per evaluation")
    print(
        f"{'script':<31}{'aiobt':>7}{'bb':>7}{'dict':>7}{'tree':>7}{'+node':>7}{'cond':>7}"
        f"{'+cond':>7}{'BT.CPP':>8}{'BT.CPP':>8}{'/bb':>6}{'/dict':>6}"
    )
    print(f"{'':<31}{'':>56}{'node':>8}{'cond':>8}")
    for name, (code, kind, attribute) in CASES.items():
        ours = bench_aiobt(code)
        by_blackboard = bench_blackboard_closure(name)
        by_dict = bench_dict_closure(name)
        tree = bench_aiobt_tree(_node(code, kind))
        condition = bench_aiobt_tree(_condition(code, attribute))
        btcpp_node = bench_btcpp(_node(code, kind))
        btcpp_condition = bench_btcpp(_condition(code, attribute))
        print(
            f"{code:<31}{ours:7.1f}{by_blackboard:7.1f}{by_dict:7.1f}{tree:7.1f}"
            f"{tree - ours:7.1f}{condition:7.1f}{condition - ours:7.1f}"
            f"{_cell(btcpp_node, 8)}{_cell(btcpp_condition, 8)}"
            f"{ours / by_blackboard:6.2f}{ours / by_dict:6.2f}"
        )
        rows += [
            _row(
                f"script {name}: vs a closure over Blackboard get/set",
                ours,
                by_blackboard,
                "closure (Blackboard.get/set)",
            ),
            _row(f"script {name}: vs a closure over a dict", ours, by_dict, "closure (dict)"),
            _row(f"script {name}: {kind} node in a tree", tree, btcpp_node, "BT.CPP"),
            _row(f"script {name}: {kind} node over the bare script", tree - ours, None, None),
            _row(f"script {name}: {attribute} in a tree", condition, btcpp_condition, "BT.CPP"),
            _row(f"script {name}: {attribute} over the bare script", condition - ours, None, None),
        ]
    if args.json is not None:
        write_json(args.json, rows)


if __name__ == "__main__":
    main()
