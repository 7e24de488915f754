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
inside the round, so a queue cannot hide it. The observed trees and a plain ``wide`` one
are ticked in turn, round after round, and their cost is given against that plain tree
(the issue's limit for aiobt: 1.3x): on a shared machine, the rows measured one after the
other drift more than the costs measured here.

Prints microseconds per node-tick and the ratios. Run: ``python benchmarks/bench_tick.py``;
``--json PATH`` also writes the rows to PATH as a JSON list of ``{"name", "aiobt", "peer",
"peer_name", "unit", "ratio"}``: each tree against BT.CPP (``peer`` null without
behaviortreepy), ``NAME/py_trees`` against py_trees where it has the tree, and
``NAME/overhead`` for each observed row against the plain tree ticked in turn with it.
"""

from __future__ import annotations

import argparse
import socket
import tempfile
import time
from collections.abc import Callable
from contextlib import AsyncExitStack, ExitStack
from pathlib import Path
from typing import Any

import anyio
from _rows import row, write_json

import aiobt
from aiobt.loggers import (
    ChromeTraceLogger,
    FileLogger2,
    Groot2Publisher,
    JsonLinesLogger,
    SqliteLogger,
)
from aiobt.observers import BatchLogger

ROUNDS = 5  # best of ROUNDS; each round runs enough ticks to last about 0.2 s
#: The observed rows: best of OBSERVED_ROUNDS rounds, each the plain tree's 0.15 s of ticks.
OBSERVED_ROUNDS = 6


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
    "wide+all": ("observer", "btlog", "sqlite", "jsonl", "chrome", "groot"),
    "+observer": ("observer",),
    "+btlog": ("btlog",),
    "+sqlite": ("sqlite",),
    "+jsonl": ("jsonl",),
    "+chrome": ("chrome",),
    "+groot": ("groot",),
}
#: The observed rows BT.CPP has (its FileLogger).
BTCPP_OBSERVED = ("wide+log", "wide+all")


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
    "groot": lambda tree, folder: Groot2Publisher(tree, _free_port_pair()),
}


def _free_port_pair() -> int:
    """A port p with p and p + 1 free on 127.0.0.1 (the Groot2 publisher's REP and PUB)."""
    for _ in range(50):
        with socket.socket() as first, socket.socket() as second:
            first.bind(("127.0.0.1", 0))
            port = int(first.getsockname()[1])
            try:
                second.bind(("127.0.0.1", port + 1))
            except OSError:
                continue
            return port
    raise RuntimeError("no two consecutive free ports on 127.0.0.1")


def _attach(shape: str, tree: aiobt.Tree, folder: Path, stack: ExitStack) -> list[BatchLogger]:
    """The observers of an observed row, closed by ``stack``."""
    return [stack.enter_context(_MAKERS[name](tree, folder)) for name in OBSERVED.get(shape, ())]


def _tree(xml: str, shape: str) -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Leaf", Leaf)
    tree = factory.create_tree_from_text(xml)
    tree._context.uses_runner = shape.endswith("/runner")
    tree.root_blackboard().set("n", 0)
    return tree


async def _ticks(tree: aiobt.Tree, loggers: list[BatchLogger], n: int) -> float:
    """Seconds ``n`` ticks take, with the loggers' flush() at the end."""
    tick = tree.tick_exactly_once
    start = time.perf_counter()
    for _ in range(n):
        await tick()
    for logger in loggers:  # what they left to threads and buffers, too
        logger.flush()
    return time.perf_counter() - start


async def _calibrate(tree: aiobt.Tree, seconds: float) -> int:
    """How many ticks of ``tree`` last about ``seconds``."""
    n = 1
    while (await _ticks(tree, [], n)) < 0.05:
        n *= 2
    return max(1, int(n * seconds / max(await _ticks(tree, [], n), 1e-9)))


def bench_aiobt(xml: str, nodes: int, shape: str = "") -> float:
    tree = _tree(xml, shape)

    async def main() -> float:
        async with tree:
            n = await _calibrate(tree, 0.2)
            best = min([await _ticks(tree, [], n) for _ in range(ROUNDS)])
            return best / n / nodes * 1e6

    return anyio.run(main)


def bench_observed_aiobt() -> dict[str, float]:
    """µs per node-tick of ``wide`` and of each observed row, ticked in turn."""
    xml, nodes = TREES["wide"]
    with tempfile.TemporaryDirectory() as folder, ExitStack() as stack:
        runs: list[tuple[str, aiobt.Tree, list[BatchLogger]]] = []
        for shape in ("wide", *OBSERVED):
            tree = _tree(xml, shape)
            place = Path(folder) / shape.replace("+", "_")
            place.mkdir()
            runs.append((shape, tree, _attach(shape, tree, place, stack)))

        async def main() -> dict[str, float]:
            async with AsyncExitStack() as scopes:
                for _, tree, _ in runs:
                    await scopes.enter_async_context(tree)
                n = await _calibrate(runs[0][1], 0.15)
                best = dict.fromkeys((shape for shape, _, _ in runs), float("inf"))
                for _ in range(OBSERVED_ROUNDS):
                    for shape, tree, loggers in runs:
                        best[shape] = min(best[shape], await _ticks(tree, loggers, n))
                return {shape: seconds / n / nodes * 1e6 for shape, seconds in best.items()}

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
def _btcpp_tree(xml: str) -> Any:
    import behaviortreepy as bt

    factory = bt.BehaviorTreeFactory()
    success = bt.NodeStatus.SUCCESS
    factory.register_simple_action("Leaf", lambda node: success)
    return factory.create_tree_from_text(xml)


def _btcpp_ticks(tree: Any, flush: Callable[[], None] | None = None) -> Callable[[int], float]:
    def ticks(n: int) -> float:
        tick = tree.tick_exactly_once
        start = time.perf_counter()
        for _ in range(n):
            tick()
        if flush is not None:
            flush()  # BT.CPP 4.8.2's flush() flushes the file, not its writer's queue
        return time.perf_counter() - start

    return ticks


def bench_btcpp(xml: str, nodes: int) -> float | None:
    try:
        tree = _btcpp_tree(xml)
    except ImportError:
        return None
    return _best(_btcpp_ticks(tree), nodes)


def bench_observed_btcpp() -> tuple[float, float] | None:
    """µs per node-tick of BT.CPP's ``wide``, without and with its FileLogger, in turn."""
    try:
        import behaviortreepy as bt
    except ImportError:
        return None
    xml, nodes = TREES["wide"]
    plain, logged = _btcpp_tree(xml), _btcpp_tree(xml)
    with tempfile.TemporaryDirectory() as folder:
        logger = bt.FileLogger(logged, str(Path(folder) / "run.btlog"))
        try:
            runs = [_btcpp_ticks(plain), _btcpp_ticks(logged, logger.flush)]
            n = 1
            while runs[0](n) < 0.05:
                n *= 2
            n = max(1, int(n * 0.15 / max(runs[0](n), 1e-9)))
            best = [float("inf"), float("inf")]
            for _ in range(OBSERVED_ROUNDS):
                for i, ticks in enumerate(runs):
                    best[i] = min(best[i], ticks(n))
        finally:
            del logger
    return best[0] / n / nodes * 1e6, best[1] / n / nodes * 1e6


def _fmt(value: float | None) -> str:
    return "     n/a" if value is None else f"{value:8.3f}"


def _ratio(a: float, b: float | None) -> str:
    return "   n/a" if b is None else f"{a / b:6.2f}"


UNIT = "µs/node-tick"


def _json_row(name: str, ours: float, peer: float | None, peer_name: str) -> dict[str, Any]:
    return row(name, ours, peer, peer_name, UNIT)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, metavar="PATH", help="also write the rows as JSON")
    args = parser.parse_args(argv)
    rows: list[dict[str, Any]] = []
    print("µs per node-tick (lower is better); ratio = aiobt / peer")
    print(
        f"{'tree':<10} {'aiobt':>8} {'py_trees':>8} {'BT.CPP':>8} {'/py_trees':>9} {'/BT.CPP':>7}"
    )

    def table_row(shape: str, ours: float, pyt: float | None, cpp: float | None) -> None:
        rows.append(_json_row(shape, ours, cpp, "BT.CPP"))
        if pyt is not None:
            rows.append(_json_row(f"{shape}/py_trees", ours, pyt, "py_trees"))
        print(
            f"{shape:<10} {_fmt(ours)} {_fmt(pyt)} {_fmt(cpp)} {_ratio(ours, pyt):>9} "
            f"{_ratio(ours, cpp):>7}"
        )

    for shape, (xml, nodes) in TREES.items():
        table_row(
            shape,
            bench_aiobt(xml, nodes, shape),
            None if "+" in shape else bench_py_trees(shape, nodes),
            bench_btcpp(xml, nodes),
        )
    ours = bench_observed_aiobt()
    theirs = bench_observed_btcpp()
    for shape in OBSERVED:
        table_row(
            shape, ours[shape], None, theirs[1] if theirs and shape in BTCPP_OBSERVED else None
        )
    print(
        f"observers attached, against a plain wide tree ticked in turn with them "
        f"({ours['wide']:.3f} µs per node-tick):"
    )
    for shape, names in OBSERVED.items():
        print(f"{shape:<10} {ours[shape] / ours['wide']:6.2f}x  aiobt: {', '.join(names)}")
        rows.append(_json_row(f"{shape}/overhead", ours[shape], ours["wide"], "aiobt wide"))
    if theirs is not None:
        print(f"{'wide+log':<10} {theirs[1] / theirs[0]:6.2f}x  BT.CPP 4.8.2: FileLogger")
    if args.json is not None:
        write_json(args.json, rows)


if __name__ == "__main__":
    main()
