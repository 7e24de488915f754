"""Many concurrent children: aiobt against bare asyncio and BT.CPP (behaviortreepy), one run.

For N = 1,000 and 10,000 children of one Parallel, each child being
  (a) a coroutine action awaiting ``anyio.sleep(0.01)``,
  (b) a ``<Sleep msec="10"/>`` node,
  (c) a coroutine action awaiting a random duration in [0, 1) s (so the tree is woken
      thousands of times at scattered moments),
it prints the wall and CPU time to completion, and the wall time to halt them all 5 ms after
the start. Baselines: bare asyncio tasks doing the same sleeps (gather, then cancel), and
BT.CPP with polled Python stateful actions (its Sleep nodes take one OS thread each, so they
are run for N = 1,000 only). Last, the process CPU time while 1,000 armed Timeouts wait 1 s.

Run: ``python benchmarks/bench_concurrency.py`` (about a minute).
"""

from __future__ import annotations

import asyncio
import random
import time
from typing import Any

import anyio

import aiobt

SEED = 7


def _durations(n: int, kind: str) -> list[float]:
    rng = random.Random(SEED)
    return [0.01] * n if kind != "random" else [rng.random() for _ in range(n)]


def _xml(n: int, leaf: str) -> str:
    return (
        '<root BTCPP_format="4"><BehaviorTree ID="Main"><Parallel>'
        + leaf * n
        + "</Parallel></BehaviorTree></root>"
    )


class Measure:
    """Wall and CPU seconds of a block."""

    def __enter__(self) -> Measure:
        self.wall0 = time.perf_counter()
        self.cpu0 = time.process_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall = time.perf_counter() - self.wall0
        self.cpu = time.process_time() - self.cpu0


# -- bare asyncio ---------------------------------------------------------------------------------
def asyncio_complete(durations: list[float]) -> Measure:
    async def main() -> Measure:
        with Measure() as m:
            await asyncio.gather(*(asyncio.sleep(d) for d in durations))
        return m

    return asyncio.run(main())


def asyncio_halt(durations: list[float]) -> float:
    async def main() -> float:
        tasks = [asyncio.ensure_future(asyncio.sleep(d)) for d in durations]
        await asyncio.sleep(0.005)
        start = time.perf_counter()
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        return time.perf_counter() - start

    return asyncio.run(main())


# -- aiobt ----------------------------------------------------------------------------------------
def _aiobt_tree(n: int, kind: str) -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()
    if kind == "sleep-node":
        return factory.create_tree_from_text(_xml(n, '<Sleep msec="10"/>'))
    durations = iter(_durations(n, kind))

    async def work(node: Any) -> bool:
        await anyio.sleep(node.delay)
        return True

    class Work(aiobt.CoroActionNode):
        def __init__(self, name: str, config: aiobt.NodeConfig) -> None:
            super().__init__(name, config, work)
            self.delay = next(durations)

    factory.register_node_type("Work", Work)
    return factory.create_tree_from_text(_xml(n, "<Work/>"))


def aiobt_complete(n: int, kind: str) -> Measure:
    tree = _aiobt_tree(n, kind)

    async def main() -> Measure:
        with Measure() as m:
            status = await tree.tick_while_running(sleep=None)
        assert status is aiobt.NodeStatus.SUCCESS, status
        return m

    return anyio.run(main)


def aiobt_halt(n: int, kind: str) -> float:
    tree = _aiobt_tree(n, kind)

    async def main() -> float:
        async with tree:
            await tree.tick_exactly_once()
            await anyio.sleep(0.005)
            start = time.perf_counter()
            await tree.halt_tree()
            return time.perf_counter() - start

    return anyio.run(main)


# -- BT.CPP ---------------------------------------------------------------------------------------
def _btcpp() -> Any:
    try:
        import behaviortreepy as bt
    except ImportError:
        return None
    return bt


def btcpp_complete(n: int, kind: str) -> Measure | None:
    bt = _btcpp()
    if bt is None or (kind == "sleep-node" and n > 1000):
        return None
    factory = bt.BehaviorTreeFactory()
    if kind == "sleep-node":
        tree = factory.create_tree_from_text(_xml(n, '<Sleep msec="10"/>'))
    else:
        durations = iter(_durations(n, kind))
        deadlines: dict[int, float] = {}
        running, success = bt.NodeStatus.RUNNING, bt.NodeStatus.SUCCESS

        def on_start(node: Any) -> Any:
            deadlines[node.full_path()] = time.perf_counter() + next(durations)
            return running

        def on_running(node: Any) -> Any:
            return success if time.perf_counter() >= deadlines[node.full_path()] else running

        factory.register_simple_stateful_action("Work", on_start, on_running)
        tree = factory.create_tree_from_text(_xml(n, "<Work/>"))
    with Measure() as m:
        tree.tick_while_running(1)
    return m


# -- idle Timeouts --------------------------------------------------------------------------------
def aiobt_idle_timeouts(n: int = 1000, seconds: float = 1.0) -> float:
    factory = aiobt.BehaviorTreeFactory()

    async def forever(node: Any) -> bool:
        await anyio.sleep_forever()
        return True

    factory.register_simple_action("Forever", forever)
    tree = factory.create_tree_from_text(_xml(n, '<Timeout msec="600000"><Forever/></Timeout>'))

    async def main() -> float:
        async with anyio.create_task_group() as group:
            group.start_soon(tree.tick_while_running, None)
            await anyio.sleep(0.2)  # the tick ran, the 1,000 tasks reached their first await
            with Measure() as m:
                await anyio.sleep(seconds)  # only the tree (and this sleep) could use CPU now
            group.cancel_scope.cancel()
        return m.cpu

    return anyio.run(main)


def btcpp_idle_timeouts(n: int = 1000, seconds: float = 1.0) -> float | None:
    bt = _btcpp()
    if bt is None:
        return None
    factory = bt.BehaviorTreeFactory()
    running = bt.NodeStatus.RUNNING
    factory.register_simple_stateful_action("Forever", lambda node: running, lambda node: running)
    tree = factory.create_tree_from_text(_xml(n, '<Timeout msec="600000"><Forever/></Timeout>'))
    tree.tick_exactly_once()
    with Measure() as m:
        end = time.perf_counter() + seconds
        while time.perf_counter() < end:
            tree.sleep(100)  # waiting, as tick_while_running does between ticks
    tree.halt_tree()
    return m.cpu


def _ms(x: float | None) -> str:
    return "     n/a" if x is None else f"{x * 1000:8.1f}"


def _ratio(a: float, b: float | None) -> str:
    return "   n/a" if not b else f"{a / b:6.2f}"


def main() -> None:
    print("times in ms; ratio = aiobt / bare asyncio")
    header = (
        f"{'case':<18} {'N':>6} | {'aiobt wall':>10} {'cpu':>8} | {'asyncio wall':>12} "
        f"{'cpu':>8} | {'BT.CPP wall':>11} | {'wall x':>6} {'cpu x':>6}"
    )
    print(header)
    for kind in ("coroutine-10ms", "sleep-node", "random"):
        for n in (1000, 10000):
            ours = aiobt_complete(n, kind)
            base = asyncio_complete(_durations(n, kind))
            cpp = btcpp_complete(n, kind)
            print(
                f"{kind:<18} {n:>6} | {_ms(ours.wall):>10} {_ms(ours.cpu)} | {_ms(base.wall):>12} "
                f"{_ms(base.cpu)} | {_ms(cpp.wall if cpp else None):>11} | "
                f"{_ratio(ours.wall, base.wall)} {_ratio(ours.cpu, base.cpu)}"
            )
    print()
    print("halt all N children 5 ms after the start (ms); ratio = aiobt / bare asyncio")
    for kind in ("coroutine-10ms", "sleep-node"):
        for n in (1000, 10000):
            ours_h = aiobt_halt(n, kind)
            base_h = asyncio_halt(_durations(n, "coroutine-10ms"))
            print(
                f"{kind:<18} {n:>6} | aiobt {_ms(ours_h)} | asyncio {_ms(base_h)} | "
                f"x {_ratio(ours_h, base_h)}"
            )
    print()
    ours_idle = aiobt_idle_timeouts()
    cpp_idle = btcpp_idle_timeouts()
    print(
        f"CPU while 1,000 Timeouts wait 1 s: aiobt {_ms(ours_idle)} ms, BT.CPP {_ms(cpp_idle)} ms"
    )


if __name__ == "__main__":
    main()
