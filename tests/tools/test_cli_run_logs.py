"""``aiobt run --log`` and ``--groot`` through the entry point: the logs read back, a
Groot2 client (pyzmq REQ on loopback, bounded waits) asking while the tree runs, bad input."""

from __future__ import annotations

import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
import zmq

from aiobt.loggers import read_btlog
from aiobt.loggers.node_table import nodes_from_tree_xml
from aiobt.loggers.recorded import read_recorded_run
from tests.ports import free_port_pair

from .conftest import DATA, NODES, TIMEOUT, run_aiobt
from .test_cli_run import GATED

#: How often (and how far apart, in seconds) a test asks for a state the run reaches soon.
POLLS = 200
POLL_INTERVAL = 0.05

#: (path, new status) of every change of run.xml's Main: Sub's Parallel waits for a, then b;
#: a SubTree resets its child as it ends, a Sequence its children before it ends.
MAIN_CHANGES = [
    ("Sequence::1", "RUNNING"),
    ("Script::2", "SUCCESS"),
    ("Wait::3", "RUNNING"),
    ("Wait::3", "SUCCESS"),
    ("Sub::4", "RUNNING"),
    ("Sub::4/Parallel::5", "RUNNING"),
    ("Sub::4/a", "RUNNING"),
    ("Sub::4/b", "RUNNING"),
    ("Sub::4/a", "SUCCESS"),
    ("Sub::4/b", "SUCCESS"),
    ("Sub::4/a", "IDLE"),
    ("Sub::4/b", "IDLE"),
    ("Sub::4/Parallel::5", "SUCCESS"),
    ("Sub::4/Parallel::5", "IDLE"),
    ("Sub::4", "SUCCESS"),
    ("Script::2", "IDLE"),
    ("Wait::3", "IDLE"),
    ("Sub::4", "IDLE"),
    ("Sequence::1", "SUCCESS"),
    ("Sequence::1", "IDLE"),
]


def test_run_log_writes_a_btlog(tmp_path: Path) -> None:
    target = tmp_path / "run.btlog"
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--quiet", "--log", str(target))
    assert done.returncode == 0, done.stderr
    log = read_btlog(target)
    nodes = nodes_from_tree_xml(log.xml)
    assert log.tree_id() == "Main"
    assert log.trailing_bytes == 0
    assert [(nodes[t.uid].path, t.status.name) for t in log.transitions] == MAIN_CHANGES


@pytest.mark.parametrize("suffix", [".db3", ".btdb"])
def test_run_log_sqlite_suffix_writes_a_sqlite_log(tmp_path: Path, suffix: str) -> None:
    target = tmp_path / f"run{suffix}"
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--quiet", "--log", str(target))
    assert done.returncode == 0, done.stderr
    assert target.read_bytes().startswith(b"SQLite format 3\x00")
    run = read_recorded_run(str(target))
    assert (run.kind, run.tree_id) == ("sqlite", "Main")
    assert [(t.node.path, t.status.name) for t in run.transitions] == MAIN_CHANGES


def test_run_log_twice_writes_both(tmp_path: Path) -> None:
    btlog, db3 = tmp_path / "a.btlog", tmp_path / "a.db3"
    done = run_aiobt(
        "run", "run.xml", "--nodes", NODES, "--quiet", "--log", str(btlog), "--log", str(db3)
    )
    assert done.returncode == 0, done.stderr
    assert [(t.node.path, t.status) for t in read_recorded_run(str(btlog)).transitions] == [
        (t.node.path, t.status) for t in read_recorded_run(str(db3)).transitions
    ]


def test_run_log_wrong_suffix_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "run.txt"
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--log", str(target))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt run: error: FileLogger2: the file extension must be [.btlog] (got '{target}')\n"
    )
    assert not target.exists()


def test_run_log_in_a_missing_directory_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "missing" / "run.btlog"
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--log", str(target))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        f"aiobt run: error: FileLogger2: cannot create '{target}': No such file or directory\n"
    )


def _ask(req: zmq.Socket[bytes], kind: bytes, unique_id: int) -> list[bytes]:
    req.send_multipart([struct.pack("<BcI", 2, kind, unique_id)])
    reply: list[bytes] = req.recv_multipart()
    assert reply[0][:6] == struct.pack("<BcI", 2, kind, unique_id)
    return reply


def test_run_groot_answers_while_the_tree_runs(tmp_path: Path) -> None:
    gate = tmp_path / "gate"
    tree = tmp_path / "gated.xml"
    tree.write_text(GATED.replace("{path}", str(gate)))
    port = free_port_pair()
    command = [sys.executable, "-m", "aiobt", "run", str(tree), "--nodes", NODES, "--quiet"]
    process = subprocess.Popen(
        [*command, "--groot", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=DATA,
    )
    req: zmq.Socket[bytes] = zmq.Context.instance().socket(zmq.REQ)
    req.setsockopt(zmq.LINGER, 0)
    req.setsockopt(zmq.RCVTIMEO, TIMEOUT * 1000)
    req.setsockopt(zmq.SNDTIMEO, TIMEOUT * 1000)
    req.connect(f"tcp://127.0.0.1:{port}")
    try:
        fulltree = _ask(req, b"T", 1)
        assert '<WaitFile name="gate"' in fulltree[1].decode()
        assert 'ID="Gated"' in fulltree[1].decode()
        # The STATUS buffer: uid (uint16) and status byte per node. The server answers from
        # the start, and while the first tick waits for the gate's first step, so it is asked
        # again (a bounded number of times) until the gate is RUNNING.
        seen = []
        for unique_id in range(2, 2 + POLLS):
            status = _ask(req, b"S", unique_id)[1]
            seen.append(dict(struct.iter_unpack("<HB", status)))
            if seen[-1][3] == 1:
                break
            time.sleep(POLL_INTERVAL)
        assert seen[-1] == {1: 1, 2: 2, 3: 1}, seen
        # Before that, only what the tick had done so far: nothing yet, or the Script done.
        assert all(
            s in ({1: 0, 2: 0, 3: 0}, {1: 1, 2: 0, 3: 0}, {1: 1, 2: 2, 3: 0}) for s in seen[:-1]
        )
    finally:
        req.close(linger=0)
        gate.touch()
        try:
            out, err = process.communicate(timeout=TIMEOUT)
        finally:
            process.kill()
    assert process.returncode == 0, err
    assert err == f"groot2: tcp://127.0.0.1:{port} (PUB :{port + 1})\n"
    assert out.startswith("SUCCESS (Gated, ")


def test_run_groot_port_in_use_exits_2() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = run_aiobt("run", "run.xml", "--nodes", NODES, "--groot", str(port))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr.startswith(
        f"aiobt run: error: Groot2Publisher: cannot bind tcp://127.0.0.1:{port} and :{port + 1}: "
    )


def test_run_groot_host_beyond_loopback_warns() -> None:
    port = free_port_pair()
    done = run_aiobt(
        "run", "run.xml", "--nodes", NODES, "--quiet", "--groot", str(port), "--groot-host", "*"
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == (
        "aiobt run: warning: --groot-host * serves the tree to Groot2 beyond this machine\n"
        f"groot2: tcp://*:{port} (PUB :{port + 1})\n"
    )
