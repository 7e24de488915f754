"""read_btlog on BT.CPP 4.10's own .btlog (golden run.btlog), its errors, and the command line
``python -m aiobt.loggers``."""

from __future__ import annotations

import json
import re
import struct
from pathlib import Path

import pytest

from aiobt import LoggerError, NodeStatus
from aiobt.loggers import read_btlog
from aiobt.loggers.btlog import main
from tests.golden import GOLDEN, golden

RUN = GOLDEN / "run.btlog"


def _golden_transitions() -> list[tuple[int, str]]:
    """(uid, new status) of every change in transitions.txt."""
    changes = []
    for line in golden("transitions.txt").splitlines():
        match = re.fullmatch(r"(\d+) \S+ \w+ -> (\w+)", line)
        if match:
            changes.append((int(match[1]), match[2]))
    return changes


def test_reads_btcpp_log() -> None:
    log = read_btlog(RUN)
    assert log.start_us == 1797532501577471
    assert log.xml == golden("groot_fulltree.xml")
    assert log.trailing_bytes == 0
    assert [(r.uid, r.status.name) for r in log.transitions] == _golden_transitions()
    decoded = re.findall(
        r"dt_us=\s*(\d+) uid=\s*(\d+) status=(\d)", golden("run.btlog.decoded.txt")
    )
    assert [(r.time_us, r.uid, int(r.status)) for r in log.transitions[: len(decoded)]] == [
        (int(t), int(u), int(s)) for t, u, s in decoded
    ]
    assert log.tree_id() == "MainTree"
    assert log.nodes()[8].path == "Child::8"


def _write(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def test_errors_name_the_file(tmp_path: Path) -> None:
    data = RUN.read_bytes()
    cases = {
        "missing.btlog": (None, "cannot read the log '{}': No such file or directory"),
        "other.btlog": (
            b"hello",
            "'{}' is not a FileLogger2 log (it does not start with b'BTCPP4-FileLogger2')",
        ),
        "short.btlog": (data[:20], "'{}': the header is cut"),
        "version.btlog": (
            data[:18] + b"\x07" + data[19:],
            "'{}': unknown FileLogger2 version 7 (aiobt reads 1)",
        ),
        "cut.btlog": (data[:100], "'{}': the tree XML or the start time is cut"),
        "status.btlog": (
            data + struct.pack("<QB", 5, 9),
            "'{}': a transition has the unknown status 9",
        ),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / name
        if content is not None:
            path.write_bytes(content)
        with pytest.raises(LoggerError) as error:
            read_btlog(path)
        assert str(error.value) == message.format(path)


def test_a_cut_last_record_is_reported_not_fatal(tmp_path: Path) -> None:
    log = read_btlog(_write(tmp_path / "cut.btlog", RUN.read_bytes()[:-4]))
    assert (len(log.transitions), log.trailing_bytes) == (75, 5)


def test_command_line_prints_and_converts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([str(RUN)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "start 1797532501577471 µs since the epoch, 76 transitions"
    assert lines[1] == "    0.035323      1  root_seq  IDLE -> RUNNING"
    assert lines[4] == "    0.038361      3  act  RUNNING -> SUCCESS"
    out = tmp_path / "trace.json"
    assert main([str(RUN), "--chrome", str(out)]) == 0
    assert json.loads(out.read_text())[0]["name"] == "process_name"
    assert main([str(tmp_path / "nope.btlog")]) == 1
    assert "error: cannot read the log" in capsys.readouterr().err


def test_statuses_are_node_statuses() -> None:
    assert {r.status for r in read_btlog(RUN).transitions} == {
        NodeStatus.IDLE,
        NodeStatus.RUNNING,
        NodeStatus.SUCCESS,
        NodeStatus.FAILURE,
    }
