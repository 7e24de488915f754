"""Replaying a ``.btlog`` in the viewer, over HTTP: the logged tree drawn as a live one, and
every node's status at any time of the run."""

from __future__ import annotations

from pathlib import Path

import anyio
import httpx
import pytest

from aiobt import BehaviorTreeFactory, LoggerError
from aiobt.loggers import FileLogger2
from aiobt.web.feed import TreeFeed

from .conftest import REPLAYED, WAIT, Gates, serve, web, write_log

DOCKING = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="mission">
      <Script code="speed := 1.5"/>
      <SubTree ID="Dock" goal="{speed}" name="dock"/>
      <SubTree ID="Dock"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock"><Sequence><Sleep msec="1"/><AlwaysSuccess/></Sequence></BehaviorTree>
</root>"""


def test_a_recorded_run_is_drawn_like_the_live_tree(tmp_path: Path) -> None:
    tree = BehaviorTreeFactory().create_tree_from_text(DOCKING)
    logger = FileLogger2(tree, tmp_path / "run.btlog")
    anyio.run(tree.tick_while_running)
    logger.close()
    gates = Gates()
    app = web.replay_viewer(tmp_path / "run.btlog")
    with serve(app, gates) as served, httpx.Client(base_url=served.url, timeout=WAIT) as client:
        data = client.get("api/trees").json()
        (replayed,) = data["trees"]
        assert replayed["label"] == "Main (replay of run.btlog)"
        assert replayed["nodes"] == TreeFeed(tree).structure()["nodes"]
        replay = replayed["replay"]
        assert replay["file"] == "run.btlog"
        assert replay["start_us"] == logger.start_us
        # Each node: IDLE -> RUNNING -> SUCCESS -> IDLE, but the synchronous Script and the
        # two AlwaysSuccess, which go to SUCCESS at once.
        assert replay["transitions"] == 3 * len(replayed["nodes"]) - 3
        end = client.get("api/trees/0/replay", params={"t": replay["duration_us"]}).json()
        assert end["nodes"] == [[i, "IDLE", "SUCCESS"] for i in range(len(replayed["nodes"]))]


def test_statuses_at_any_time(tmp_path: Path) -> None:
    log = write_log(tmp_path / "crafted.btlog")
    tree = BehaviorTreeFactory().create_tree_from_text(REPLAYED)
    gates = Gates()
    app = web.viewer(tree, logs=[log], writable=True)
    with serve(app, gates) as served, httpx.Client(base_url=served.url, timeout=WAIT) as client:
        trees = client.get("api/trees").json()["trees"]
        assert [t["label"] for t in trees] == ["Replayed", "Replayed (replay of crafted.btlog)"]
        assert "replay" not in trees[0]
        assert trees[1]["replay"]["duration_us"] == 800_000

        def at(t: int | str) -> list[list[object]]:
            answer = client.get("api/trees/1/replay", params={"t": t}).json()
            nodes: list[list[object]] = answer["nodes"]
            return nodes

        assert at(0) == [[0, "IDLE", None], [1, "IDLE", None], [2, "IDLE", None]]
        assert at(250_000) == [
            [0, "RUNNING", "RUNNING"],
            [1, "RUNNING", "RUNNING"],
            [2, "IDLE", None],
        ]
        # A transition at the very time counts.
        assert at(400_000) == [
            [0, "RUNNING", "RUNNING"],
            [1, "SUCCESS", "SUCCESS"],
            [2, "RUNNING", "RUNNING"],
        ]
        assert at(750_000) == [
            [0, "FAILURE", "FAILURE"],
            [1, "SUCCESS", "SUCCESS"],
            [2, "FAILURE", "FAILURE"],
        ]
        late = client.get("api/trees/1/replay", params={"t": 5_000_000}).json()
        assert late["time_us"] == 800_000
        assert late["nodes"] == [
            [0, "IDLE", "FAILURE"],
            [1, "IDLE", "SUCCESS"],
            [2, "IDLE", "FAILURE"],
        ]
        bad = client.get("api/trees/1/replay", params={"t": "soon"})
        assert (bad.status_code, bad.json()) == (
            400,
            {"error": "t must be microseconds since the log's start (got 'soon')"},
        )
        live = client.get("api/trees/0/replay")
        assert (live.status_code, live.json()) == (
            409,
            {"error": "tree 0 is live: it has no replay"},
        )
        assert client.get("api/trees/1/blackboard").json() == []
        write = client.post("api/trees/1/blackboard", json={"key": "x", "value": 1})
        assert (write.status_code, write.json()) == (
            409,
            {"error": "tree 1 is a replay of a log: it does not run"},
        )
        assert client.get("api/trees/2/replay").status_code == 404


def test_a_file_that_is_not_a_log(tmp_path: Path) -> None:
    path = tmp_path / "notes.btlog"
    path.write_bytes(b"hello")
    with pytest.raises(LoggerError) as caught:
        web.replay_viewer(path)
    assert str(caught.value) == (
        f"'{path}' is not a FileLogger2 log (it does not start with b'BTCPP4-FileLogger2')"
    )
    with pytest.raises(LoggerError) as missing:
        web.viewer(logs=[tmp_path / "absent.btlog"])
    assert str(missing.value).startswith(f"cannot read the log '{tmp_path / 'absent.btlog'}': ")
