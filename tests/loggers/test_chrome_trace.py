"""ChromeTraceLogger and write_chrome_trace_from_btlog: a Trace Event Format array, one row per
node, a slice per RUNNING period, instants for immediate results and skips."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt import LoggerError
from aiobt.loggers import ChromeTraceLogger, read_btlog, write_chrome_trace_from_btlog
from aiobt.testing import wrap_main
from tests.golden import GOLDEN, probe_tree, run_probe

pytestmark = pytest.mark.anyio


def _events(path: Path) -> list[dict[str, Any]]:
    events = json.loads(path.read_text(encoding="utf-8"))
    assert isinstance(events, list)
    return events


def _check_probe(events: list[dict[str, Any]]) -> None:
    names = {e["tid"]: e["args"]["name"] for e in events if e.get("name") == "thread_name"}
    assert names[1] == "root_seq" and names[11] == "Child::8/child_ok" and len(names) == 15
    act = [e for e in events if e["ph"] == "X" and e["tid"] == 3]
    assert len(act) == 2  # two runs, RUNNING for two ticks each
    assert act[0]["name"] == "act" and act[0]["cat"] == "Action"
    assert act[0]["args"] == {"path": "act", "status": "SUCCESS"} and act[0]["dur"] > 0
    root = [e for e in events if e["ph"] == "X" and e["tid"] == 1]
    assert (
        root[0]["ts"] <= act[0]["ts"]
        and act[0]["ts"] + act[0]["dur"] <= root[0]["ts"] + root[0]["dur"]
    )
    script = [e for e in events if e.get("tid") == 2 and e["ph"] == "i"]
    assert [e["args"]["status"] for e in script] == ["SUCCESS", "SUCCESS"]
    inverter = [e for e in events if e["ph"] == "X" and e["tid"] == 13]
    assert [e["args"]["status"] for e in inverter] == ["FAILURE", "FAILURE"]


async def test_live_trace_of_the_probe(tmp_path: Path) -> None:
    path = tmp_path / "run.json"
    tree = probe_tree()
    with ChromeTraceLogger(tree, path):
        await run_probe(tree)
    events = _events(path)
    assert events[0] == {
        "ph": "M",
        "pid": 1,
        "name": "process_name",
        "args": {"name": "aiobt MainTree"},
    }
    _check_probe(events)


def test_trace_of_btcpps_log(tmp_path: Path) -> None:
    """The golden .btlog BT.CPP 4.10 wrote converts to the same picture."""
    path = tmp_path / "btcpp.json"
    write_chrome_trace_from_btlog(read_btlog(GOLDEN / "run.btlog"), path)
    _check_probe(_events(path))


def _by_name(path: Path) -> dict[tuple[str, str], dict[str, Any]]:
    return {(e["name"], e["ph"]): e for e in _events(path) if e["ph"] != "M"}


async def test_skipped_and_halted_nodes(tmp_path: Path) -> None:
    path = tmp_path / "run.json"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main(
            '<Sequence><AlwaysSuccess name="skip" _skipIf="true"/>'
            '<Timeout msec="1"><Sleep name="slow" msec="100000"/></Timeout></Sequence>'
        )
    )
    with ChromeTraceLogger(tree, path):
        assert await tree.tick_while_running() is aiobt.NodeStatus.FAILURE
    by_name = _by_name(path)
    assert by_name[("skip (skipped)", "i")]["args"]["status"] == "SKIPPED"
    assert by_name[("slow", "X")]["args"]["status"] == "IDLE"  # halted by the timeout
    assert by_name[("Timeout", "X")]["args"]["status"] == "FAILURE"


async def test_a_node_still_running_when_the_trace_ends(tmp_path: Path) -> None:
    path = tmp_path / "run.json"
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<Sleep name="pending" msec="100000"/>')
    )
    async with tree:
        with ChromeTraceLogger(tree, path):
            assert await tree.tick_once() is aiobt.NodeStatus.RUNNING
    assert _by_name(path)[("pending", "X")]["args"]["status"] == "RUNNING"


def test_file_that_cannot_be_created(tmp_path: Path) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    with pytest.raises(LoggerError) as error:
        ChromeTraceLogger(tree, tmp_path / "no" / "run.json")
    assert str(error.value) == (
        f"ChromeTraceLogger: cannot create '{tmp_path / 'no' / 'run.json'}': "
        "No such file or directory"
    )
