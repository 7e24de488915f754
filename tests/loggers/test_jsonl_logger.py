"""JsonLinesLogger: the documented schema (docs/observability.md), line by line."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt import LoggerError
from aiobt.loggers import JsonLinesLogger
from aiobt.loggers.jsonl_logger import SCHEMA
from aiobt.testing import wrap_main
from tests.golden import probe_tree, run_probe

pytestmark = pytest.mark.anyio


def _lines(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


async def test_header_transitions_and_end(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    tree = probe_tree()
    with JsonLinesLogger(tree, path) as logger:
        await run_probe(tree)
    lines = _lines(path)
    header, transitions, end = lines[0], lines[1:-1], lines[-1]
    assert header["type"] == "tree"
    assert header["schema"] == SCHEMA == "aiobt.jsonl/1"
    assert header["time_us"] == logger.start_us
    assert header["tree_id"] == "MainTree"
    assert header["nodes"][:2] == [
        {
            "uid": 1,
            "path": "root_seq",
            "name": "root_seq",
            "id": "Sequence",
            "kind": "Control",
            "parent": None,
        },
        {
            "uid": 2,
            "path": "Script::2",
            "name": "Script",
            "id": "Script",
            "kind": "Action",
            "parent": 1,
        },
    ]
    assert header["nodes"][4]["parent"] == 4  # the subtree's root hangs under its SubTree
    assert len(header["nodes"]) == 15
    assert {line["type"] for line in transitions} == {"transition"}
    assert len(transitions) == 76
    assert end == {"type": "end", "time_us": end["time_us"], "transitions": 76}
    first = transitions[0]
    assert first == {
        "type": "transition",
        "time_us": first["time_us"],
        "uid": 1,
        "path": "root_seq",
        "prev": "IDLE",
        "status": "RUNNING",
    }
    act_done = next(t for t in transitions if t["uid"] == 3 and t["status"] == "SUCCESS")
    act_start = next(t for t in transitions if t["uid"] == 3 and t["status"] == "RUNNING")
    assert act_done["duration_us"] == act_done["time_us"] - act_start["time_us"]
    assert all("duration_us" not in t for t in transitions if t["prev"] != "RUNNING")
    times = [t["time_us"] for t in transitions]
    assert times == sorted(times) and times[0] >= header["time_us"]


async def test_skipped_nodes_and_odd_names_in_a_stream() -> None:
    stream = io.StringIO()
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<AlwaysSuccess name="a &quot;quoted&quot; é/name" _skipIf="true"/>')
    )
    logger = JsonLinesLogger(tree, stream)
    await tree.tick_while_running()
    logger.close()
    assert not stream.closed  # a stream given is left open
    lines = [json.loads(line) for line in stream.getvalue().splitlines()]
    assert [(t["path"], t["prev"], t["status"]) for t in lines[1:-1]] == [
        ('a "quoted" é/name', "IDLE", "SKIPPED"),
        ('a "quoted" é/name', "SKIPPED", "IDLE"),
    ]


def test_file_that_cannot_be_created(tmp_path: Path) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    with pytest.raises(LoggerError) as error:
        JsonLinesLogger(tree, tmp_path / "no" / "run.jsonl")
    assert str(error.value) == (
        f"JsonLinesLogger: cannot create '{tmp_path / 'no' / 'run.jsonl'}': "
        "No such file or directory"
    )
