"""A 100,000-node tree in aiobt and BT.CPP (behaviortreepy), in one run: build, one tick,
halt; time and memory per node.

The tree: a Sequence of 1,000 Sequences of 99 leaves (100,001 nodes), the leaves built-in
``AlwaysSuccess`` (BT.CPP: the same; never Sleep, which starts a thread per node).

Rows (µs per node, except the memory rows, bytes per node):
  scale/build        ``create_tree_from_text()`` of the text (parse, check, build);
  scale/build/plan   ``create_tree()`` of the same tree again (aiobt: from its plan; BT.CPP:
                     from the document it keeps);
  scale/tick         one tick, every node ticked once;
  scale/halt         ``halt_tree()`` after that tick (the tree completed: the halt walks
                     the 100,001 nodes);
  scale/memory       what one more tree keeps, per node: tracemalloc's count for aiobt
                     (Python objects), the process's resident-set growth for BT.CPP (C++
                     objects, outside tracemalloc).

Run: ``python benchmarks/bench_scale.py [--json rows.json]`` (rows as in bench_create.py).
"""

from __future__ import annotations

import gc
import resource
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import anyio
from _rows import json_path, report, rows

import aiobt

GROUPS = 1000
NODES = 1 + GROUPS * 100
TEXT = (
    '<root BTCPP_format="4"><BehaviorTree ID="Scale"><Sequence>'
    + f"<Sequence>{'<AlwaysSuccess/>' * 99}</Sequence>" * GROUPS
    + "</Sequence></BehaviorTree></root>"
)
ROUNDS = 3


def _seconds(run: Callable[[], object]) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def _rss_bytes() -> int:
    """The process's resident set now (Linux /proc), else its peak."""
    try:
        with open("/proc/self/statm", encoding="ascii") as stream:
            return int(stream.read().split()[1]) * resource.getpagesize()
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def bench_aiobt() -> dict[str, float]:
    factory = aiobt.BehaviorTreeFactory()
    rows: dict[str, float] = {}
    rows["scale/build"] = _seconds(lambda: factory.create_tree_from_text(TEXT))
    gc.collect()
    rows["scale/build/plan"] = min(_seconds(factory.create_tree) for _ in range(ROUNDS))
    tree = factory.create_tree()
    assert sum(1 for _ in tree.iter_nodes()) == NODES

    async def tick_and_halt(tree: aiobt.Tree) -> tuple[float, float]:
        async with tree:
            start = time.perf_counter()
            status = await tree.tick_exactly_once()
            ticked = time.perf_counter() - start
            assert status is aiobt.NodeStatus.SUCCESS
            start = time.perf_counter()
            await tree.halt_tree()
            return ticked, time.perf_counter() - start

    rows["scale/tick"], rows["scale/halt"] = anyio.run(tick_and_halt, tree)
    del tree
    gc.collect()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        kept = factory.create_tree()
        gc.collect()
        after = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert kept.root_node is not None
    result = {name: seconds * 1e6 / NODES for name, seconds in rows.items()}
    result["scale/memory"] = (after - before) / NODES
    return result


def bench_btcpp() -> dict[str, float] | None:
    try:
        import behaviortreepy as bt
    except ImportError:
        return None
    factory = bt.BehaviorTreeFactory()
    rows: dict[str, float] = {}
    trees: list[Any] = []
    rows["scale/build"] = _seconds(lambda: trees.append(factory.create_tree_from_text(TEXT)))
    factory.register_behavior_tree_from_text(TEXT)  # BT.CPP's create_tree_from_text keeps none
    # The memory first, while nothing was freed that the allocator could hand out again.
    before = _rss_bytes()
    trees.append(factory.create_tree("Scale"))
    after = _rss_bytes()
    rows["scale/build/plan"] = min(
        _seconds(lambda: trees.append(factory.create_tree("Scale"))) for _ in range(ROUNDS)
    )
    tree = trees[-1]
    trees.clear()
    start = time.perf_counter()
    status = tree.tick_exactly_once()
    rows["scale/tick"] = time.perf_counter() - start
    assert status == bt.NodeStatus.SUCCESS
    rows["scale/halt"] = _seconds(tree.halt_tree)
    result = {name: seconds * 1e6 / NODES for name, seconds in rows.items()}
    result["scale/memory"] = (after - before) / NODES
    return result


def main() -> None:
    path = json_path(__doc__.splitlines()[0])
    table = rows(
        bench_aiobt(),
        bench_btcpp(),
        unit=lambda name: "B/node" if name == "scale/memory" else "µs/node",
    )
    report(f"{NODES:,} nodes; per node (lower is better); ratio = aiobt / BT.CPP", table, path)


if __name__ == "__main__":
    main()
