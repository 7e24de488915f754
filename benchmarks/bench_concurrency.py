"""Many concurrent children: aiobt against bare tasks (asyncio, trio) and BT.CPP, one run.

For N = 1,000 and 10,000 children of one Parallel, the wall time to completion of:
  - coroutine actions awaiting a 10 ms sleep, against bare tasks awaiting the same call:
    ``asyncio.sleep`` on asyncio (the headline row), ``anyio.sleep`` on asyncio (what
    portable actions await: anyio's backend lookup is paid by both sides), ``trio.sleep``
    and ``anyio.sleep`` on trio (bare tasks in one nursery);
  - ``<Sleep msec="10"/>`` nodes (the tree's timer heap), against bare asyncio tasks
    awaiting ``asyncio.sleep(0.01)`` and against BT.CPP (whose Sleep takes one OS thread a
    node, so only for N = 1,000);
  - coroutine actions awaiting a random duration in [0, 1) s (the tree woken thousands of
    times at scattered moments): the process CPU time, against bare asyncio tasks;
then the wall time to halt all N (sleeping 60 s) 5 ms after the start, and the process CPU
time while 1,000
armed Timeouts wait 1 s (against BT.CPP, which polls).

Every row is the best of ``--rounds`` rounds; aiobt and its peer take turns within each
round, after a full garbage collection (building a tree of N nodes is not timed, and its
objects are not left for the timed part to collect). The machine is usually shared: the
ratios of one run are what to compare, not the raw times of two runs.

BT.CPP rows need ``behaviortreepy``; without it their peer is null.

Run: ``python benchmarks/bench_concurrency.py [--rounds 5] [--json rows.json]``
(about a minute). ``--json`` writes the rows as a list of
``{"name", "aiobt", "peer", "peer_name", "unit", "ratio"}``.
"""

from __future__ import annotations

import argparse
import asyncio
import gc
import random
import sys
import time
from collections.abc import Awaitable, Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any, overload

import anyio
from _rows import row, write_json

import aiobt

SEED = 7
SIZES = (1000, 10000)
SLEEP = 0.01

#: The sleeps a coroutine action (and its bare peer) can await, by name.
SleepFunction = Callable[[float], Awaitable[object]]


async def _trio_sleep(seconds: float) -> None:
    import trio

    await trio.sleep(seconds)


SLEEPS: dict[str, SleepFunction] = {
    "asyncio.sleep": asyncio.sleep,
    "anyio.sleep": anyio.sleep,
    "trio.sleep": _trio_sleep,
}


@dataclass
class Row:
    """One line of the results; times in ``unit``, ``ratio`` = aiobt / peer."""

    name: str
    aiobt: float
    peer: float | None
    peer_name: str
    unit: str = "ms"

    @property
    def ratio(self) -> float | None:
        return None if not self.peer else self.aiobt / self.peer

    def as_dict(self) -> dict[str, Any]:
        return row(self.name, self.aiobt, self.peer, self.peer_name, self.unit)


#: What the halted children sleep: long enough that every one is still waiting when the
#: halt comes, however long the first tick took.
HALTED_SLEEP = 60.0


def _durations(n: int, kind: str) -> list[float]:
    rng = random.Random(SEED)
    if kind == "random":
        return [rng.random() for _ in range(n)]
    return [HALTED_SLEEP if kind.endswith("-halted") else SLEEP] * n


def _xml(n: int, leaf: str) -> str:
    return (
        '<root BTCPP_format="4"><BehaviorTree ID="Main"><Parallel>'
        + leaf * n
        + "</Parallel></BehaviorTree></root>"
    )


class Measure:
    """Wall and CPU seconds of a block (after a full collection)."""

    wall = 0.0
    cpu = 0.0

    def __enter__(self) -> Measure:
        gc.collect()
        self.wall0 = time.perf_counter()
        self.cpu0 = time.process_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall = time.perf_counter() - self.wall0
        self.cpu = time.process_time() - self.cpu0


# -- bare tasks -----------------------------------------------------------------------------------
def bare_complete(durations: list[float], sleep: str, backend: str) -> Measure:
    """Bare tasks awaiting ``sleep``: gathered on asyncio, a nursery on trio."""
    sleep_function = SLEEPS[sleep]
    m = Measure()
    if backend == "asyncio":

        async def main_asyncio() -> None:
            with m:
                await asyncio.gather(*(sleep_function(d) for d in durations))

        asyncio.run(main_asyncio())
    else:
        import trio

        async def main_trio() -> None:
            with m:
                async with trio.open_nursery() as nursery:
                    for d in durations:
                        nursery.start_soon(sleep_function, d)

        trio.run(main_trio)
    return m


def asyncio_halt(durations: list[float]) -> float:
    async def main() -> float:
        tasks = [asyncio.ensure_future(asyncio.sleep(d)) for d in durations]
        await asyncio.sleep(0.005)
        gc.collect()
        start = time.perf_counter()
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        return time.perf_counter() - start

    return asyncio.run(main())


# -- aiobt ----------------------------------------------------------------------------------------
def _aiobt_tree(n: int, kind: str, sleep: str = "anyio.sleep") -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()
    if kind.startswith("sleep-node"):
        msec = int(_durations(1, kind)[0] * 1000)
        return factory.create_tree_from_text(_xml(n, f'<Sleep msec="{msec}"/>'))
    durations = iter(_durations(n, kind))
    sleep_function = SLEEPS[sleep]

    async def work(node: Any) -> bool:
        await sleep_function(node.delay)
        return True

    class Work(aiobt.CoroActionNode):
        def __init__(self, name: str, config: aiobt.NodeConfig) -> None:
            super().__init__(name, config, work)
            self.delay = next(durations)

    factory.register_node_type("Work", Work)
    return factory.create_tree_from_text(_xml(n, "<Work/>"))


def aiobt_complete(
    n: int, kind: str, sleep: str = "anyio.sleep", backend: str = "asyncio"
) -> Measure:
    tree = _aiobt_tree(n, kind, sleep)
    m = Measure()

    async def main() -> None:
        with m:
            status = await tree.tick_while_running(sleep=None)
        assert status is aiobt.NodeStatus.SUCCESS, status

    anyio.run(main, backend=backend)
    return m


def aiobt_halt(n: int, kind: str) -> float:
    tree = _aiobt_tree(n, f"{kind}-halted")

    async def main() -> float:
        async with tree:
            await tree.tick_exactly_once()
            await anyio.sleep(0.005)
            gc.collect()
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
        tree = factory.create_tree_from_text(_xml(n, f'<Sleep msec="{int(SLEEP * 1000)}"/>'))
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


# -- rows -----------------------------------------------------------------------------------------
def _best(
    rounds: int, ours: Callable[[], float], peer: Callable[[], float | None]
) -> tuple[float, float | None]:
    """Best of ``rounds`` of each, taking turns (the machine's load drifts)."""
    mine: list[float] = []
    theirs: list[float] = []
    for _ in range(rounds):
        mine.append(ours())
        other = peer()
        if other is not None:
            theirs.append(other)
    return min(mine), (min(theirs) if theirs else None)


@overload
def _ms(seconds: float) -> float: ...
@overload
def _ms(seconds: float | None) -> float | None: ...
def _ms(seconds: float | None) -> float | None:
    return None if seconds is None else seconds * 1000.0


def _aiobt_time(
    n: int, kind: str, sleep: str = "anyio.sleep", backend: str = "asyncio", *, cpu: bool = False
) -> float:
    m = aiobt_complete(n, kind, sleep, backend)
    return m.cpu if cpu else m.wall


def _bare_time(
    durations: list[float], sleep: str, backend: str = "asyncio", *, cpu: bool = False
) -> float:
    m = bare_complete(durations, sleep, backend)
    return m.cpu if cpu else m.wall


def _btcpp_time(n: int, kind: str) -> float | None:
    m = btcpp_complete(n, kind)
    return None if m is None else m.wall


def _row(
    name: str,
    rounds: int,
    ours: Callable[[], float],
    peer: Callable[[], float | None],
    peer_name: str,
) -> Row:
    mine, theirs = _best(rounds, ours, peer)
    return Row(name, _ms(mine), _ms(theirs), peer_name)


def coroutine_rows(rounds: int) -> list[Row]:
    cases = (
        ("asyncio", "asyncio.sleep"),
        ("asyncio", "anyio.sleep"),
        ("trio", "trio.sleep"),
        ("trio", "anyio.sleep"),
    )
    return [
        _row(
            f"{backend}: {n:,} coroutine actions awaiting {sleep}(0.01), wall",
            rounds,
            partial(_aiobt_time, n, "10ms", sleep, backend),
            partial(_bare_time, [SLEEP] * n, sleep, backend),
            f"bare {backend} tasks awaiting {sleep}",
        )
        for backend, sleep in cases
        for n in SIZES
    ]


def sleep_node_rows(rounds: int) -> list[Row]:
    rows = []
    for n in SIZES:
        name = f"asyncio: {n:,} <Sleep msec=10/>, wall"
        ours = partial(_aiobt_time, n, "sleep-node")
        bare = partial(_bare_time, [SLEEP] * n, "asyncio.sleep")
        rows.append(_row(name, rounds, ours, bare, "bare asyncio tasks awaiting asyncio.sleep"))
        if n <= 1000:  # BT.CPP's Sleep takes a thread a node
            cpp = partial(_btcpp_time, n, "sleep-node")
            rows.append(_row(f"{name} vs BT.CPP", rounds, ours, cpp, "BT.CPP (a thread per Sleep)"))
    return rows


def btcpp_coroutine_rows(rounds: int) -> list[Row]:
    """Coroutine actions against BT.CPP's polled stateful actions, wall to completion."""
    return [
        _row(
            f"asyncio: {n:,} coroutine actions awaiting {label}, wall vs BT.CPP",
            1 if kind == "random" else rounds,
            partial(_aiobt_time, n, kind),
            partial(_btcpp_time, n, kind),
            "BT.CPP polled stateful actions",
        )
        for kind, label in (("10ms", "anyio.sleep(0.01)"), ("random", "a random 0-1 s"))
        for n in SIZES
    ]


def random_cpu_rows(rounds: int) -> list[Row]:
    return [
        _row(
            f"asyncio: {n:,} coroutine actions awaiting anyio.sleep(random 0-1 s), CPU",
            rounds,
            partial(_aiobt_time, n, "random", cpu=True),
            partial(_bare_time, _durations(n, "random"), "anyio.sleep", cpu=True),
            "bare asyncio tasks awaiting anyio.sleep",
        )
        for n in SIZES
    ]


def halt_rows(rounds: int) -> list[Row]:
    return [
        _row(
            f"asyncio: halt {n:,} {label} 5 ms after the start, wall",
            rounds,
            partial(aiobt_halt, n, kind),
            partial(asyncio_halt, [HALTED_SLEEP] * n),
            "cancelling bare asyncio tasks",
        )
        for kind, label in (("10ms", "coroutine actions"), ("sleep-node", "<Sleep msec=10/>"))
        for n in SIZES
    ]


def idle_rows() -> list[Row]:
    return [
        Row(
            "asyncio: CPU while 1,000 armed Timeouts wait 1 s vs BT.CPP",
            _ms(aiobt_idle_timeouts()),
            _ms(btcpp_idle_timeouts()),
            "BT.CPP (tree.sleep between ticks)",
        )
    ]


def _print(row: Row) -> None:
    peer = "n/a" if row.peer is None else f"{row.peer:.1f}"
    ratio = "n/a" if row.ratio is None else f"{row.ratio:.2f}x"
    print(f"{row.name:<72} {row.aiobt:8.1f} | {peer:>8} {ratio:>7}  ({row.peer_name})", flush=True)


def main(argv: Sequence[str] | None = None) -> list[Row]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=5, help="best of ROUNDS (default 5)")
    parser.add_argument("--json", type=Path, metavar="PATH", help="write the rows as JSON")
    args = parser.parse_args(argv)
    rounds = max(1, args.rounds)
    print(
        f"Python {sys.version.split()[0]}; {args.rounds} rounds; times in ms (aiobt | peer ratio)"
    )
    rows: list[Row] = []
    groups: list[Callable[[], list[Row]]] = [
        partial(coroutine_rows, rounds),
        partial(sleep_node_rows, rounds),
        partial(btcpp_coroutine_rows, rounds),
        partial(random_cpu_rows, max(1, rounds // 2)),
        partial(halt_rows, rounds),
        idle_rows,
    ]
    for group in groups:
        for line in group():
            _print(line)
            rows.append(line)
    if args.json is not None:
        write_json(args.json, [line.as_dict() for line in rows])
    return rows


if __name__ == "__main__":
    main()
