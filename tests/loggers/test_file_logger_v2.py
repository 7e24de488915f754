"""FileLogger2: byte-compatible with BT.CPP's .btlog, timestamps aside: against BT.CPP 4.10's
log of the probe (golden run.btlog) and against behaviortreepy's FileLogger (BT.CPP 4.8.2)
for the same run."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt import LoggerError, NodeStatus
from aiobt.loggers import FileLogger2, read_btlog
from aiobt.loggers.btlog import MAGIC, RECORD
from aiobt.testing import wrap_main
from tests.golden import GOLDEN, PROBE_WITH_LEAVES, canonical_xml, probe_tree, run_probe

pytestmark = pytest.mark.anyio


def _split(data: bytes) -> tuple[bytes, bytes, list[bytes]]:
    """(the header up to the XML, the XML, each record without its 6 time bytes)."""
    length = int.from_bytes(data[19:23], "little")
    records = data[23 + length + 8 :]
    size = RECORD.size
    return (
        data[:23],
        data[23 : 23 + length],
        [records[i + 6 : i + size] for i in range(0, len(records), size)],
    )


async def test_probe_log_matches_btcpp_timestamps_aside(tmp_path: Path) -> None:
    tree = probe_tree()
    with FileLogger2(tree, tmp_path / "run.btlog"):
        await run_probe(tree)
    ours, theirs = (tmp_path / "run.btlog").read_bytes(), (GOLDEN / "run.btlog").read_bytes()
    our_header, our_xml, our_records = _split(ours)
    their_header, their_xml, their_records = _split(theirs)
    # Same magic, version and XML length (the XML differs in port order only).
    assert our_header == their_header
    assert canonical_xml(our_xml.decode()) == canonical_xml(their_xml.decode())
    assert our_records == their_records
    assert len(ours) == len(theirs)


async def test_times_are_microseconds_since_the_start(tmp_path: Path) -> None:
    tree = probe_tree()
    logger = FileLogger2(tree, tmp_path / "run.btlog")
    await run_probe(tree)
    logger.close()
    log = read_btlog(tmp_path / "run.btlog")
    assert log.start_us == logger.start_us
    times = [r.time_us for r in log.transitions]
    assert times == sorted(times)
    assert 0 <= times[0] < 60_000_000


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


def _their_log(bt: Any, path: Path, expected: int) -> bytes:
    """behaviortreepy's log of three runs, once its writer thread wrote ``expected`` records.

    BT.CPP 4.8.2's FileLogger2 drops the queued records when it is destroyed before its
    writer thread ran (4.10 waits for that thread): so wait for them, at most 5 s.
    """
    factory = bt.BehaviorTreeFactory()
    factory.register_simple_action("Leaf", lambda node: bt.NodeStatus.SUCCESS)
    tree = factory.create_tree_from_text(PROBE_WITH_LEAVES)
    logger = bt.FileLogger(tree, str(path))
    for _ in range(3):
        assert tree.tick_while_running(0) == bt.NodeStatus.SUCCESS
    deadline = time.monotonic() + 5.0
    while len(_split(path.read_bytes())[2]) < expected and time.monotonic() < deadline:
        time.sleep(0.01)
        logger.flush()
    del logger
    return path.read_bytes()


@pytest.mark.oracle
async def test_same_run_as_behaviortreepy_file_logger(bt: Any, tmp_path: Path) -> None:
    ours = aiobt.BehaviorTreeFactory()
    ours.register_simple_action("Leaf", lambda node: NodeStatus.SUCCESS)
    tree = ours.create_tree_from_text(PROBE_WITH_LEAVES)
    with FileLogger2(tree, tmp_path / "ours.btlog"):
        for _ in range(3):
            assert await tree.tick_while_running(0) is NodeStatus.SUCCESS

    our_header, our_xml, our_records = _split((tmp_path / "ours.btlog").read_bytes())
    theirs = _their_log(bt, tmp_path / "theirs.btlog", len(our_records))
    their_header, their_xml, their_records = _split(theirs)
    assert our_header[:19] == their_header[:19] == MAGIC + b"\x01"
    trees = [canonical_xml(x.decode())[3][:3] for x in (our_xml, their_xml)]
    assert trees[0] == trees[1]
    assert our_records == their_records
    assert len(our_records) == 3 * 49


def test_extension_must_be_btlog(tmp_path: Path) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    with pytest.raises(LoggerError) as error:
        FileLogger2(tree, tmp_path / "run.log")
    assert str(error.value) == (
        f"FileLogger2: the file extension must be [.btlog] (got '{tmp_path / 'run.log'}')"
    )
    with pytest.raises(LoggerError) as error:
        FileLogger2(tree, tmp_path / "no" / "run.btlog")
    assert str(error.value) == (
        f"FileLogger2: cannot create '{tmp_path / 'no' / 'run.btlog'}': No such file or directory"
    )


def test_uids_beyond_uint16_are_refused(tmp_path: Path) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    tree.subtrees[0].nodes[0].uid = 70_000  # as in a tree of 70,000 nodes
    with pytest.raises(LoggerError) as error:
        FileLogger2(tree, tmp_path / "run.btlog")
    assert str(error.value) == (
        "FileLogger2: the tree has 1 nodes, but the format stores node uids as uint16 "
        "(at most 65535)"
    )


async def test_flush_writes_what_happened_so_far(tmp_path: Path) -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main('<Sequence><AlwaysSuccess/><AlwaysSuccess _skipIf="true"/></Sequence>')
    )
    path = tmp_path / "run.btlog"
    with FileLogger2(tree, path) as logger:
        await tree.tick_while_running()
        logger.flush()
        log = read_btlog(path)
        assert [(r.uid, r.status.name) for r in log.transitions] == [
            (1, "RUNNING"),
            (2, "SUCCESS"),
            (3, "SKIPPED"),
            (3, "IDLE"),
            (2, "IDLE"),
            (1, "SUCCESS"),
            (1, "IDLE"),
        ]
    logger.close()  # closing twice is fine
    assert repr(logger) == f"<FileLogger2 {str(path)!r} closed>"
