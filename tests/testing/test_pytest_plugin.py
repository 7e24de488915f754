"""The pytest plugin: fixtures, the virtual-time ``anyio_backend`` recipe, the entry point."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path

import anyio
import pytest

import aiobt
from aiobt.testing import TransitionRecorder, VirtualClock, current_virtual_clock, wrap_main
from aiobt.testing.pytest_plugin import _clock_of, virtual_anyio_backend


def test_bt_factory_is_a_fresh_factory(bt_factory: aiobt.BehaviorTreeFactory) -> None:
    assert isinstance(bt_factory, aiobt.BehaviorTreeFactory)
    assert bt_factory.registered_behavior_trees() == []


async def test_virtual_clock_is_the_clock_of_the_running_loop(virtual_clock: VirtualClock) -> None:
    assert current_virtual_clock() is virtual_clock
    before = virtual_clock.current_time()
    await anyio.sleep(90)
    assert virtual_clock.current_time() - before == pytest.approx(90)


async def test_bt_recorder_records_a_tree(
    bt_factory: aiobt.BehaviorTreeFactory,
    bt_recorder: Callable[[aiobt.Tree], TransitionRecorder],
) -> None:
    tree = bt_factory.create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    recorder = bt_recorder(tree)
    assert await tree.run() is aiobt.NodeStatus.SUCCESS
    assert recorder.ticks == [["AlwaysSuccess IDLE->SUCCESS", "AlwaysSuccess SUCCESS->IDLE"]]


@pytest.mark.parametrize(
    "backend",
    ["asyncio", ("asyncio", {"debug": True}), ("trio", {}), "trio-mock"],
    ids=["name", "asyncio-options", "trio-options", "other-clock"],
)
def test_clock_of_a_real_time_backend_is_none(backend: object) -> None:
    if backend == "trio-mock":
        from trio.testing import MockClock

        backend = ("trio", {"clock": MockClock(autojump_threshold=0)})
    assert _clock_of(backend) is None


def test_clock_of_a_virtual_backend_is_its_clock() -> None:
    clock = VirtualClock()
    assert _clock_of(clock.anyio_backend("asyncio")) is clock
    assert _clock_of(clock.anyio_backend("trio")) is clock


def test_virtual_anyio_backend_refuses_an_unknown_backend() -> None:
    with pytest.raises(ValueError, match="supports the backends"):
        virtual_anyio_backend("curio")


USER_CONFTEST = """
    from aiobt.testing.pytest_plugin import virtual_anyio_backend

    anyio_backend = virtual_anyio_backend()
"""

USER_TEST = """
    import anyio

    from aiobt.testing import wrap_main


    async def test_timeout(bt_factory, virtual_clock, bt_recorder):
        tree = bt_factory.create_tree_from_text(
            wrap_main('<Timeout msec="30000"><Sleep msec="60000"/></Timeout>')
        )
        recorder = bt_recorder(tree)
        start = virtual_clock.current_time()
        assert (await tree.run()).name == "FAILURE"
        assert virtual_clock.current_time() - start == 30.0
        assert recorder.ticks[0][0] == "Timeout IDLE->RUNNING"
"""

MISCONFIGURED_TEST = """
    async def test_needs_the_recipe(virtual_clock):
        pass
"""


def test_a_user_project_gets_the_fixtures_through_the_entry_point(tmp_path: Path) -> None:
    """The plugin loads by itself (entry point ``pytest11``); the conftest recipe puts
    every test on virtual time on both backends; without it, ``virtual_clock`` says how."""
    (tmp_path / "pytest.ini").write_text("[pytest]\nanyio_mode = auto\n")
    good = tmp_path / "good"
    good.mkdir()
    (good / "conftest.py").write_text(textwrap.dedent(USER_CONFTEST))
    (good / "test_user.py").write_text(textwrap.dedent(USER_TEST))
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "test_bad.py").write_text(textwrap.dedent(MISCONFIGURED_TEST))
    completed = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rE", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=tmp_path,
    )
    output = completed.stdout
    # good: test_timeout on asyncio and trio; bad: an error per backend anyio tries.
    assert "2 passed, " in output, output
    assert "failed" not in output, output
    assert "ERROR bad/test_bad.py::test_needs_the_recipe" in output
    assert "ERROR good/" not in output
    assert "anyio_backend = virtual_anyio_backend()" in output
