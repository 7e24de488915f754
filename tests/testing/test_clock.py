"""Virtual time: Sleep, Delay, Timeout and ``anyio.sleep`` take no real time, on both backends."""

from __future__ import annotations

import time

import anyio
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.testing import (
    ScriptedCoroAction,
    VirtualClock,
    VirtualTimeEventLoop,
    current_virtual_clock,
    register_scripted,
    run_virtual,
    wrap_main,
)
from tests.loop_probe import recorded_io_waits


async def test_sleep_takes_no_real_time(virtual_clock: VirtualClock) -> None:
    started = anyio.current_time()
    with recorded_io_waits() as waits:
        await anyio.sleep(3600)
    assert anyio.current_time() - started == 3600
    assert virtual_clock.current_time() == anyio.current_time()
    assert waits and set(waits) == {0}  # the loop only polled: it never waited in real time


async def test_current_virtual_clock_is_the_fixture_clock(virtual_clock: VirtualClock) -> None:
    assert current_virtual_clock() is virtual_clock


async def test_timeout_of_30_s_fires_after_exactly_30_virtual_seconds_in_milliseconds(
    virtual_clock: VirtualClock,
) -> None:
    """The point of virtual time: a tree with a 30 s Timeout is tested in milliseconds."""
    factory = aiobt.BehaviorTreeFactory()
    drive = register_scripted(factory, "Drive", ScriptedCoroAction, steps=[(3600.0, "SUCCESS")])
    tree = factory.create_tree_from_text(wrap_main('<Timeout msec="30000"><Drive/></Timeout>'))
    started = virtual_clock.current_time()
    with recorded_io_waits() as waits:
        status = await tree.run()
    assert status is NodeStatus.FAILURE
    assert virtual_clock.current_time() - started == pytest.approx(30.0, abs=1e-9)
    assert drive.only.counters.halts == 1
    assert waits and set(waits) == {0}  # no real wait: milliseconds, whatever the machine


async def test_delay_and_sleep_nodes_take_their_exact_virtual_durations(
    virtual_clock: VirtualClock,
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    xml = wrap_main(
        '<Sequence><Delay delay_msec="1500"><AlwaysSuccess/></Delay><Sleep msec="250"/></Sequence>'
    )
    tree = factory.create_tree_from_text(xml)
    started = virtual_clock.current_time()
    assert await tree.run() is NodeStatus.SUCCESS
    assert virtual_clock.current_time() - started == pytest.approx(1.75, abs=1e-9)


async def test_move_on_after_and_concurrent_sleeps_follow_virtual_time() -> None:
    started = anyio.current_time()
    with anyio.move_on_after(5) as scope:
        await anyio.sleep(100)
    assert scope.cancelled_caught
    async with anyio.create_task_group() as group:
        group.start_soon(anyio.sleep, 0.1)
        group.start_soon(anyio.sleep, 0.3)
    assert anyio.current_time() - started == pytest.approx(5.3, abs=1e-9)


async def test_jump_moves_the_clock_forward(virtual_clock: VirtualClock) -> None:
    started = anyio.current_time()
    virtual_clock.jump(10)
    assert anyio.current_time() - started == pytest.approx(10)
    with pytest.raises(ValueError, match="time can't go backwards"):
        virtual_clock.jump(-1)


@pytest.mark.parametrize("backend", ["asyncio", "trio"])
def test_run_virtual_runs_a_tree_and_reports_its_time(backend: str) -> None:
    factory = aiobt.BehaviorTreeFactory()
    tree = factory.create_tree_from_text(wrap_main('<Sleep msec="45000"/>'))
    clock = VirtualClock()
    assert run_virtual(tree.run, backend=backend, clock=clock) is NodeStatus.SUCCESS
    assert clock.current_time() == pytest.approx(45.0)


def test_run_virtual_passes_arguments_and_backend_options() -> None:
    async def add(a: int, b: int) -> int:
        await anyio.sleep(1)
        loop_clock = current_virtual_clock()
        assert loop_clock is not None
        return a + b

    assert run_virtual(add, 1, 2, backend_options={"debug": True}) == 3
    with pytest.raises(ValueError, match=r"virtual time sets \['loop_factory'\] itself"):
        run_virtual(add, 1, 2, backend_options={"loop_factory": VirtualTimeEventLoop})


def test_unknown_backend_is_refused() -> None:
    with pytest.raises(ValueError, match=r"supports the backends \('asyncio', 'trio'\)"):
        VirtualClock().backend_options("curio")


def test_negative_autojump_threshold_is_refused() -> None:
    with pytest.raises(ValueError, match="autojump_threshold must be >= 0"):
        VirtualClock(autojump_threshold=-1)


def test_current_virtual_clock_is_none_on_a_real_clock() -> None:
    async def read() -> VirtualClock | None:
        return current_virtual_clock()

    assert anyio.run(read) is None
    assert anyio.run(read, backend="trio") is None
    with pytest.raises(RuntimeError, match="needs a running event loop"):
        current_virtual_clock()


def test_virtual_loop_still_waits_for_threads() -> None:
    """With no timer armed the loop blocks on I/O for real, so a thread can call back."""

    async def main() -> int:
        return await anyio.to_thread.run_sync(lambda: 42)

    assert run_virtual(main) == 42
    assert run_virtual(main, backend="trio") == 42


def test_autojump_threshold_waits_that_long_for_io_before_jumping() -> None:
    clock = VirtualClock(autojump_threshold=0.01)

    async def main() -> None:
        await anyio.sleep(60)

    started_real = time.perf_counter()
    run_virtual(main, clock=clock)
    assert clock.current_time() == pytest.approx(60)
    assert time.perf_counter() - started_real >= 0.01
