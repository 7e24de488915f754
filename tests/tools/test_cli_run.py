"""``aiobt run`` through its entry point: result line, exit statuses, progress line, errors,
and the viewer it serves with --web (on 127.0.0.1, bounded waits)."""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import httpx
import pytest

from .conftest import DATA, NODES, TIMEOUT, run_aiobt

GATED = """<root BTCPP_format="4">
  <BehaviorTree ID="Gated">
    <Sequence>
      <Script code="answer := 42"/>
      <WaitFile name="gate" path="{path}"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


@pytest.mark.parametrize(
    ("tree", "status", "code"),
    [("Main", "SUCCESS", 0), ("Fails", "FAILURE", 1), ("Skips", "SKIPPED", 3)],
)
def test_run_prints_the_result_and_exits_with_its_status(tree: str, status: str, code: int) -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--tree", tree)
    assert done.returncode == code, done.stderr
    assert re.fullmatch(rf"{status} \({tree}, \d+\.\d{{3}} s\)\n", done.stdout)


def test_run_progress_line_names_the_running_actions() -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES)
    lines = done.stderr.splitlines()
    assert re.fullmatch(
        r"\[ +\d+\.\d s\] (running: .+|nothing running) \| \d+ finished, \d+ failed", lines[0]
    )


def test_run_quiet_on_trio() -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--backend", "trio", "--quiet")
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout.startswith("SUCCESS (Main, ")


def test_run_exception_in_a_node_exits_4() -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--tree", "Raises", "--quiet")
    assert (done.returncode, done.stdout) == (4, "")
    assert done.stderr == (
        "aiobt run: error: Exception in node 'Boom::1' [Boom]: the motor caught fire\n"
    )


def test_run_tree_that_does_not_load_exits_2() -> None:
    done = run_aiobt("run", "errors.xml", "--nodes", NODES)
    assert done.returncode == 2
    assert done.stderr == (
        'aiobt run: error: File "errors.xml", line 4: Node not recognized: Wiat (did you mean '
        "'Wait'?) (aiobt validate errors.xml lists every error)\n"
    )


def test_run_unknown_tree_exits_2() -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--tree", "Nope")
    assert done.returncode == 2
    assert done.stderr.startswith("aiobt run: error: Can't find a tree with name: Nope")


def test_run_web_needs_asyncio() -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--web", "--backend", "trio")
    assert (done.returncode, done.stderr) == (
        2,
        "aiobt run: error: --web serves with uvicorn, which needs --backend asyncio\n",
    )


@pytest.fixture
def gated(
    tmp_path: Path, request: pytest.FixtureRequest
) -> Iterator[tuple[subprocess.Popen[str], Path, str]]:
    """``aiobt run --web`` of a tree waiting for a file; yields the process, that file and
    the viewer's URL."""
    gate = tmp_path / "gate"
    tree = tmp_path / "gated.xml"
    tree.write_text(GATED.replace("{path}", str(gate)))
    log = tmp_path / "stderr.txt"
    with log.open("w") as stderr:
        process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "aiobt",
                "run",
                str(tree),
                "--nodes",
                NODES,
                "--web",
                "--port",
                "0",
                "--linger",
                "0",
                *getattr(request, "param", ("--quiet",)),
            ],
            stdout=subprocess.PIPE,
            stderr=stderr,
            text=True,
            cwd=DATA,
        )
    try:
        url = None
        deadline = time.monotonic() + TIMEOUT
        while url is None and time.monotonic() < deadline and process.poll() is None:
            match = re.search(r"viewer: (http://127\.0\.0\.1:\d+/)", log.read_text())
            url = match[1] if match else None
            time.sleep(0.05)
        assert url is not None, log.read_text()
        # The viewer listens before the tree's first tick: wait (bounded) until the Script ran.
        with httpx.Client(base_url=url, timeout=10) as client:
            for _ in range(200):
                if client.get("api/trees/0/blackboard").json()[0]["entries"] == {"answer": 42}:
                    break
                time.sleep(0.05)
        yield process, gate, url
    finally:
        gate.touch()
        try:
            process.wait(TIMEOUT)
        finally:
            process.kill()
            if process.stdout is not None:
                process.stdout.close()


def test_run_web_serves_the_running_tree_read_only(
    gated: tuple[subprocess.Popen[str], Path, str],
) -> None:
    process, gate, url = gated
    with httpx.Client(base_url=url, timeout=10) as client:
        trees = client.get("api/trees").json()
        assert trees["writable"] is False
        assert [n["path"] for n in trees["trees"][0]["nodes"]] == [
            "Sequence::1",
            "Script::2",
            "gate",
        ]
        board = client.get("api/trees/0/blackboard").json()
        assert board[0]["entries"] == {"answer": 42}
        refused = client.post("api/trees/0/blackboard", json={"key": "x", "value": 1})
        assert refused.status_code == 403
        page = client.get("")
        assert page.headers["content-type"].startswith("text/html")
    gate.touch()
    assert process.wait(TIMEOUT) == 0
    assert process.stdout is not None
    assert process.stdout.read().startswith("SUCCESS (Gated, ")


@pytest.mark.parametrize("gated", [("--writable", "--quiet")], indirect=True)
def test_run_web_writable_writes_the_blackboard(
    gated: tuple[subprocess.Popen[str], Path, str],
) -> None:
    _, _, url = gated
    with httpx.Client(base_url=url, timeout=10) as client:
        assert client.get("api/trees").json()["writable"] is True
        written = client.post("api/trees/0/blackboard", json={"key": "answer", "value": 7})
        assert written.json() == {"ok": True}
        assert client.get("api/trees/0/blackboard").json()[0]["entries"] == {"answer": 7}
        clash = client.post("api/trees/0/blackboard", json={"key": "answer", "value": "seven"})
        assert clash.status_code == 409


def test_run_web_port_in_use_exits_2() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = run_aiobt("run", "run.xml", "--nodes", NODES, "--web", "--port", str(port))
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.endswith(
        f"aiobt run: error: the viewer could not listen on 127.0.0.1:{port}\n"
    )


RELOADED = """<root BTCPP_format="4">
  <BehaviorTree ID="Gated">
    <ScriptCondition code="answer == 42"/>
  </BehaviorTree>
</root>
"""


def _run_reloading(tmp_path: Path, change: Callable[[Path, Path], object]) -> tuple[int, str, str]:
    """``aiobt run --reload`` on a tree waiting on a gate file; ``change(tree, gate)`` is
    called while it runs. Returns the exit status, stdout and stderr (bounded waits)."""
    gate = tmp_path / "gate"
    tree = tmp_path / "gated.xml"
    tree.write_text(GATED.replace("{path}", str(gate)))
    process = subprocess.Popen(
        [sys.executable, "-m", "aiobt", "run", str(tree), "--nodes", NODES, "--reload"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=DATA,
    )
    try:
        time.sleep(1.0)  # the old tree is running, waiting on its gate
        change(tree, gate)
        out, err = process.communicate(timeout=TIMEOUT)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    return process.returncode, out, err


def test_run_reload_replaces_the_tree_and_carries_the_blackboard(tmp_path: Path) -> None:
    """Rewriting the file halts the running tree and runs the new one, which sees the
    blackboard the old one wrote (``answer``)."""
    code, out, err = _run_reloading(tmp_path, lambda tree, gate: tree.write_text(RELOADED))
    assert code == 0, err
    assert f"aiobt run: reloaded {tmp_path / 'gated.xml'}" in err
    assert out.startswith("SUCCESS (Gated, ")


def test_run_reload_keeps_the_old_tree_when_the_new_file_does_not_load(tmp_path: Path) -> None:
    def break_then_open(tree: Path, gate: Path) -> None:
        tree.write_text("<root BTCPP_format='4'><BehaviorTree ID='Gated'><Nope/>")
        time.sleep(1.0)
        gate.touch()  # the old tree goes on and ends

    code, out, err = _run_reloading(tmp_path, break_then_open)
    assert code == 0, err
    assert "aiobt run: reload refused, the tree runs on:" in err
    assert out.startswith("SUCCESS (Gated, ")


def test_run_reload_with_a_logger_is_refused() -> None:
    done = run_aiobt("run", "run.xml", "--nodes", NODES, "--reload", "--log", "x.btlog")
    assert done.returncode == 2
    assert done.stderr == (
        "aiobt run: error: --reload cannot be combined with --web, --log or --groot: they "
        "observe one tree\n"
    )
