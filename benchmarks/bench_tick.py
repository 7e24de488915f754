"""Tick cost of the same trees in aiobt, py_trees and BT.CPP (behaviortreepy), in one run.

Trees, each with Python leaves that succeed:
  wide   a Sequence of 10 Sequences of 100 leaves (1,011 nodes per tick);
  deep   a chain of 400 nested Sequences over one leaf (401 nodes per tick);
  leaf   one leaf (1 node per tick: the fixed cost of a tick).
``wide+pre`` is ``wide`` with a ``_skipIf="false"`` pre-condition and a ``_post`` script on
every leaf in aiobt and BT.CPP (py_trees has no equivalent). ``wide/runner`` is ``wide``
ticked through the greenlet runner, as every tree holding a coroutine action is (so that a
halt inside the tick can wait for a cleanup): the runner's cost per tick, spread over 1,011
nodes; the peers' column is their plain ``wide``.
``wide+log`` is ``wide`` observed: in aiobt a ``TreeObserver``, a ``FileLogger2`` and a
``SqliteLogger``; in BT.CPP its ``FileLogger`` (the only logger behaviortreepy has).
``wide+all`` adds aiobt's ``JsonLinesLogger`` and ``ChromeTraceLogger``; the rows after
them attach one of aiobt's observers each. Every observed round ends with ``flush()`` of
its loggers, timed: what a logger leaves to a thread (SqliteLogger's inserts) is paid
inside the round, so a queue cannot hide it. Their cost is also given against the same
engine's ``wide`` row (the issue's limit for aiobt: 1.3x).

Prints microseconds per node-tick and the ratios. Run: ``python benchmarks/bench_tick.py``.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import anyio

import aiobt
from aiobt.loggers import ChromeTraceLogger, FileLogger2, JsonLinesLogger, SqliteLogger
from aiobt.observers import BatchLogger

ROUNDS = 5  # best of ROUNDS; each round runs enough ticks to last about 0.2 s


def _xml_wide(leaf: str) -> str:
    inner = "".join(f"<Sequence>{leaf * 100}</Sequence>" for _ in range(10))
    return _wrap(f"<Sequence>{inner}</Sequence>")


def _xml_deep(leaf: str, depth: int = 400) -> str:
    return _wrap("<Sequence>" * depth + leaf + "</Sequence>" * depth)


def _wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


PLAIN_LEAF = "<Leaf/>"
PRE_LEAF = '<Leaf _skipIf="false" _post="n := 1"/>'

TREES: dict[str, tuple[str, int]] = {
    "wide": (_xml_wide(PLAIN_LEAF), 1011),
    "deep": (_xml_deep(PLAIN_LEAF), 401),
    "leaf": (_wrap(PLAIN_LEAF), 1),
    "wide+pre": (_xml_wide(PRE_LEAF), 1011),
    "wide/runner": (_xml_wide(PLAIN_LEAF), 1011),
}
#: The observers of each observed row (its tree is ``wide``).
OBSERVED: dict[str, tuple[str, ...]] = {
    "wide+log": ("observer", "btlog", "sqlite"),
    "wide+all": ("observer", "btlog", "sqlite", "jsonl", "chrome"),
    "+observer": ("observer",),
    "+btlog": ("btlog",),
    "+sqlite": ("sqlite",),
    "+jsonl": ("jsonl",),
    "+chrome": ("chrome",),
}
#: The observed rows BT.CPP has (its FileLogger).
BTCPP_OBSERVED = ("wide+log", "wide+all")
for _shape in OBSERVED:
    TREES[_shape] = TREES["wide"]


def _best(run_ticks: Callable[[int], float], nodes: int) -> float:
    """Best µs per node-tick over ROUNDS; ``run_ticks(n)`` returns the seconds n ticks took."""
    n = 1
    while run_ticks(n) < 0.05:
        n *= 2
    n = max(1, int(n * 0.2 / max(run_ticks(n), 1e-9)))
    return min(run_ticks(n) for _ in range(ROUNDS)) / n / nodes * 1e6


# -- aiobt --------------------------------------------------------------------------------------
class Leaf(aiobt.SyncActionNode):
    def tick(self) -> aiobt.NodeStatus:
        return aiobt.NodeStatus.SUCCESS


_MAKERS: dict[str, Callable[[aiobt.Tree, Path], BatchLogger]] = {
    "observer": lambda tree, folder: aiobt.TreeObserver(tree),
    "btlog": lambda tree, folder: FileLogger2(tree, folder / "run.btlog"),
    "sqlite": lambda tree, folder: SqliteLogger(tree, folder / "run.db3"),
    "jsonl": lambda tree, folder: JsonLinesLogger(tree, folder / "run.jsonl"),
    "chrome": lambda tree, folder: ChromeTraceLogger(tree, folder / "run.json"),
}


def _attach(shape: str, tree: aiobt.Tree, folder: Path, stack: ExitStack) -> list[BatchLogger]:
    """The observers of an observed row, closed by ``stack``."""
    return [stack.enter_context(_MAKERS[name](tree, folder)) for name in OBSERVED.get(shape, ())]


def bench_aiobt(xml: str, nodes: int, shape: str = "") -> float:
    with tempfile.TemporaryDirectory() as folder, ExitStack() as stack:
        return _bench_aiobt(xml, nodes, shape, Path(folder), stack)


def _bench_aiobt(xml: str, nodes: int, shape: str, folder: Path, stack: ExitStack) -> float:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Leaf", Leaf)
    tree = factory.create_tree_from_text(xml)
    tree._context.uses_runner = shape.endswith("/runner")
    tree.root_blackboard().set("n", 0)
    loggers = _attach(shape, tree, folder, stack)

    async def main() -> float:
        async with tree:

            async def ticks(n: int) -> float:
                tick = tree.tick_exactly_once
                start = time.perf_counter()
                for _ in range(n):
                    await tick()
                for logger in loggers:  # what they left to threads and buffers, too
                    logger.flush()
                return time.perf_counter() - start

            n = 1
            while (await ticks(n)) < 0.05:
                n *= 2
            n = max(1, int(n * 0.2 / max(await ticks(n), 1e-9)))
            best = min([await ticks(n) for _ in range(ROUNDS)])
            return best / n / nodes * 1e6

    return anyio.run(main)


# -- py_trees -----------------------------------------------------------------------------------
def bench_py_trees(shape: str, nodes: int) -> float | None:
    try:
        import py_trees
    except ImportError:
        return None

    class PyLeaf(py_trees.behaviour.Behaviour):
        def update(self) -> Any:
            return py_trees.common.Status.SUCCESS

    def seq(children: list[Any]) -> Any:
        return py_trees.composites.Sequence("s", memory=False, children=children)

    if shape.startswith("wide"):
        root = seq([seq([PyLeaf("l") for _ in range(100)]) for _ in range(10)])
    elif shape == "deep":
        root = PyLeaf("l")
        for _ in range(400):
            root = seq([root])
    else:
        root = PyLeaf("l")

    def ticks(n: int) -> float:
        start = time.perf_counter()
        for _ in range(n):
            root.tick_once()
        return time.perf_counter() - start

    return _best(ticks, nodes)


# -- BT.CPP -------------------------------------------------------------------------------------
def bench_btcpp(xml: str, nodes: int, shape: str = "") -> float | None:
    try:
        import behaviortreepy as bt
    except ImportError:
        return None
    factory = bt.BehaviorTreeFactory()
    success = bt.NodeStatus.SUCCESS
    factory.register_simple_action("Leaf", lambda node: success)
    tree = factory.create_tree_from_text(xml)
    if shape in BTCPP_OBSERVED:
        with tempfile.TemporaryDirectory() as folder:
            logger = bt.FileLogger(tree, str(Path(folder) / "run.btlog"))
            try:
                return _bench_btcpp_tree(tree, nodes, logger.flush)
            finally:
                del logger
    return _bench_btcpp_tree(tree, nodes)


def _bench_btcpp_tree(tree: Any, nodes: int, flush: Callable[[], None] | None = None) -> float:
    def ticks(n: int) -> float:
        tick = tree.tick_exactly_once
        start = time.perf_counter()
        for _ in range(n):
            tick()
        if flush is not None:
            flush()  # BT.CPP 4.8.2's flush() flushes the file, not its writer's queue
        return time.perf_counter() - start

    return _best(ticks, nodes)


def _fmt(value: float | None) -> str:
    return "     n/a" if value is None else f"{value:8.3f}"


def _ratio(a: float, b: float | None) -> str:
    return "   n/a" if b is None else f"{a / b:6.2f}"


def main() -> None:
    print("µs per node-tick (lower is better); ratio = aiobt / peer")
    print(
        f"{'tree':<10} {'aiobt':>8} {'py_trees':>8} {'BT.CPP':>8} {'/py_trees':>9} {'/BT.CPP':>7}"
    )
    ours_by_shape: dict[str, float] = {}
    theirs_by_shape: dict[str, float | None] = {}
    for shape, (xml, nodes) in TREES.items():
        ours = ours_by_shape[shape] = bench_aiobt(xml, nodes, shape)
        pyt = None if "+" in shape else bench_py_trees(shape, nodes)
        observed_only_here = shape in OBSERVED and shape not in BTCPP_OBSERVED
        cpp = theirs_by_shape[shape] = (
            None if observed_only_here else bench_btcpp(xml, nodes, shape)
        )
        print(
            f"{shape:<10} {_fmt(ours)} {_fmt(pyt)} {_fmt(cpp)} {_ratio(ours, pyt):>9} "
            f"{_ratio(ours, cpp):>7}"
        )
    print("observers attached, against the same tree without them:")
    for shape, names in OBSERVED.items():
        ratio = ours_by_shape[shape] / ours_by_shape["wide"]
        print(f"{shape:<10} {ratio:6.2f}x  aiobt: {', '.join(names)}")
    cpp_plain = theirs_by_shape["wide"]
    cpp_logged = theirs_by_shape["wide+log"]
    if cpp_plain is not None and cpp_logged is not None:
        print(f"{'wide+log':<10} {cpp_logged / cpp_plain:6.2f}x  BT.CPP 4.8.2: FileLogger")


if __name__ == "__main__":
    main()
