"""Cost of one script evaluation: aiobt, a hand-written Python closure, and BT.CPP.

Scripts:
  inc    ``a:=a+1``                        (a holds an int)
  cond   ``a < 1000000 && b == 'x'``       (a = 0, b = 'x')
  tern   ``x := y > 3 ? 'big' : 'small'``  (y = 5)

Columns, in ns per evaluation:
  aiobt    ``script(bb, enums)`` on a blackboard holding the entries (timeit's own loop cost
           subtracted);
  closure  the same logic written by hand over a dict, e.g. ``d["a"] = d["a"] + 1``;
  tree     aiobt inside a tree: a Sequence of 1000 Script (or ScriptCondition) nodes minus a
           Sequence of 1000 AlwaysSuccess, divided by 1000;
  BT.CPP   the same trees in BehaviorTree.CPP 4.8.2 (behaviortreepy), when installed.

Run: ``python benchmarks/bench_script.py``.
"""

from __future__ import annotations

import time
import timeit
from collections.abc import Callable
from typing import Any
from xml.sax.saxutils import quoteattr

import anyio

import aiobt
from aiobt.script import parse_script

ROUNDS = 5  # best of ROUNDS
NODES = 1000

# name -> (script, the node that runs it in a tree)
CASES: dict[str, tuple[str, str]] = {
    "inc": ("a:=a+1", "Script"),
    "cond": ("a < 1000000 && b == 'x'", "ScriptCondition"),
    "tern": ("x := y > 3 ? 'big' : 'small'", "Script"),
}


def _closures(d: dict[str, Any]) -> dict[str, Callable[[], object]]:
    def inc() -> None:
        d["a"] = d["a"] + 1

    def cond() -> object:
        return d["a"] < 1000000 and d["b"] == "x"

    def tern() -> None:
        d["x"] = "big" if d["y"] > 3 else "small"

    return {"inc": inc, "cond": cond, "tern": tern}


def _entries() -> dict[str, Any]:
    return {"a": 0, "b": "x", "y": 5, "x": "small"}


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
    bb = aiobt.Blackboard.create()
    for key, value in _entries().items():
        bb.set(key, value)
    enums: dict[str, int] = {}
    return _per_call_ns("script(bb, enums)", {"script": script, "bb": bb, "enums": enums})


def bench_closure(name: str) -> float:
    function = _closures(_entries())[name]
    return _per_call_ns("function()", {"function": function})


def _tree_xml(node: str) -> str:
    body = f"<Sequence>{node * NODES}</Sequence>"
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


def _node(code: str, kind: str) -> str:
    return f"<{kind} code={quoteattr(code)}/>"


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


def bench_aiobt_tree(code: str, kind: str) -> float:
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
        scripts = await seconds_per_tick(_tree_xml(_node(code, kind)))
        empty = await seconds_per_tick(_tree_xml("<AlwaysSuccess/>"))
        return (scripts - empty) / NODES * 1e9

    result: float = anyio.run(main)
    return result


def bench_btcpp(code: str, kind: str) -> float | None:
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

    scripts = seconds_per_tick(_tree_xml(_node(code, kind)))
    empty = seconds_per_tick(_tree_xml("<AlwaysSuccess/>"))
    return (scripts - empty) / NODES * 1e9


def main() -> None:
    header = (
        f"{'script':<34}{'aiobt':>8}{'closure':>9}{'tree':>8}{'BT.CPP':>9}"
        f"{'aiobt/closure':>15}{'aiobt/BT.CPP':>14}"
    )
    print("ns per evaluation")
    print(header)
    for name, (code, kind) in CASES.items():
        ours = bench_aiobt(code)
        closure = bench_closure(name)
        tree = bench_aiobt_tree(code, kind)
        btcpp = bench_btcpp(code, kind)
        btcpp_text = f"{btcpp:9.1f}" if btcpp is not None else f"{'-':>9}"
        ratio = f"{ours / btcpp:14.2f}" if btcpp else f"{'-':>14}"
        print(
            f"{code:<34}{ours:8.1f}{closure:9.1f}{tree:8.1f}{btcpp_text}"
            f"{ours / closure:15.2f}{ratio}"
        )


if __name__ == "__main__":
    main()
