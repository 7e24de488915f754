"""Breakpoints set from the viewer, over HTTP: refused unless the viewer was created with
``breakpoints=True``; with it, the tree pauses before the node (the event loop serving the
page all the while) and goes on when the page says "continue"."""

from __future__ import annotations

from collections.abc import Iterator

import anyio
import httpx

from aiobt import BehaviorTreeFactory, NodeStatus
from aiobt.web.breakpoints import Breakpoints

from .conftest import WAIT, Gates, Served, serve, web
from .test_app import events

MAIN = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="mission">
      <Script code="speed := 1.5"/>
      <Gate name="drive"/>
      <AlwaysSuccess name="arrive"/>
    </Sequence>
  </BehaviorTree>
</root>"""
ARRIVE = 3  # the index of "arrive" in tree.iter_nodes() order
REFUSED = {"error": "this viewer sets no breakpoints: create it with viewer(..., breakpoints=True)"}


def _pauses(response: httpx.Response) -> Iterator[object]:
    """The node each ``breakpoints`` event says the tick waits before."""
    for kind, data in events(response):
        if kind == "breakpoints":
            yield data["paused"]


def _paused_at_arrive(served: Served, response: httpx.Response) -> Iterator[object]:
    """With the breakpoint on "arrive" set and the tree started: open the gate before it,
    see the stream say "not paused", then "paused at arrive"; the stream's next pauses."""
    pauses = _pauses(response)
    assert next(pauses) is None
    served.gates.open("drive")
    assert next(pauses) == ARRIVE
    return pauses


def test_refused_without_the_permission() -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with (
        serve(web.viewer(tree, writable=True), gates) as served,
        httpx.Client(base_url=served.url, timeout=WAIT) as client,
    ):
        assert client.get("api/trees").json()["breakpoints"] is False
        for method, path in [
            ("GET", "api/trees/0/breakpoints"),
            ("PUT", f"api/trees/0/breakpoints/{ARRIVE}"),
            ("DELETE", f"api/trees/0/breakpoints/{ARRIVE}"),
            ("POST", "api/trees/0/continue"),
        ]:
            answer = client.request(method, path)
            assert (answer.status_code, answer.json()) == (403, REFUSED), (method, path)
    assert list(tree.iter_nodes())[ARRIVE]._conditions is None


def test_pause_before_the_node_then_continue() -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with (
        serve(web.viewer(tree, breakpoints=True), gates) as served,
        httpx.Client(base_url=served.url, timeout=WAIT) as client,
    ):
        assert client.get("api/trees").json()["breakpoints"] is True
        put = client.put(f"api/trees/0/breakpoints/{ARRIVE}")
        assert put.json() == {"breakpoints": [ARRIVE], "paused": None, "version": 1}
        missing = client.put("api/trees/0/breakpoints/9")
        assert (missing.status_code, missing.json()) == (
            404,
            {"error": "tree 0 has no node 9"},
        )
        nothing = client.post("api/trees/0/continue")
        assert (nothing.status_code, nothing.json()) == (
            409,
            {"error": "the tree is not paused at a breakpoint"},
        )
        result = served.run(tree)
        with client.stream("GET", "api/events") as response:
            pauses = _paused_at_arrive(served, response)
            # Paused before the tick: "arrive" is not ticked yet, the root still RUNNING,
            # and the server (same event loop) answers.
            state = client.get("api/trees/0/breakpoints").json()
            assert state == {"breakpoints": [ARRIVE], "paused": ARRIVE, "version": 2}
            assert list(tree.iter_nodes())[ARRIVE].status is NodeStatus.IDLE
            assert tree.root_node.status is NodeStatus.RUNNING
            assert client.post("api/trees/0/continue").json() == {"ok": True}
            assert next(pauses) is None
        assert result() is NodeStatus.SUCCESS
        cleared = client.delete(f"api/trees/0/breakpoints/{ARRIVE}")
        assert cleared.json() == {"breakpoints": [], "paused": None, "version": 4}
        # No breakpoint left: a second run does not pause.
        assert served.run(tree)() is NodeStatus.SUCCESS


def test_removing_the_breakpoint_a_tick_waits_at_ends_the_pause_in_its_reply() -> None:
    """The reply to DELETE already says "not paused", though the released tick only goes on
    at its next turn in the loop: a page shows the newest state it is given (``version``),
    and a reply saying "paused" that came after the stream's "not paused" left the page
    showing a pause for ever."""
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with (
        serve(web.viewer(tree, breakpoints=True), gates) as served,
        httpx.Client(base_url=served.url, timeout=WAIT) as client,
    ):
        client.put(f"api/trees/0/breakpoints/{ARRIVE}")
        result = served.run(tree)
        with client.stream("GET", "api/events") as response:
            pauses = _paused_at_arrive(served, response)
            cleared = client.delete(f"api/trees/0/breakpoints/{ARRIVE}")
            assert cleared.json() == {"breakpoints": [], "paused": None, "version": 4}
            assert next(pauses) is None
        assert result() is NodeStatus.SUCCESS
        assert client.get("api/trees/0/breakpoints").json()["version"] == 4


def test_closing_the_viewer_lets_a_paused_tree_go_on() -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    app = web.viewer(tree, breakpoints=True)
    with serve(app, gates) as served, httpx.Client(base_url=served.url, timeout=WAIT) as client:
        client.put("api/trees/0/breakpoints/1")  # the Script, ticked first
        result = served.run(tree)
        with client.stream("GET", "api/events") as response:
            # The run may have paused before the stream opened: None first or not.
            assert next(p for p in _pauses(response) if p is not None) == 1
        served.portal.call(app.close)
        served.gates.open("drive")
        assert result() is NodeStatus.SUCCESS


async def test_continue_from_another_thread() -> None:
    """The viewer may be served by another thread than the tree's loop (asyncio or trio)."""
    factory = BehaviorTreeFactory()
    tree = factory.create_tree_from_text(MAIN.replace('<Gate name="drive"/>', ""))
    breakpoints = Breakpoints(tree)
    breakpoints.set(2)
    async with anyio.create_task_group() as group:
        done: list[NodeStatus] = []

        async def run() -> None:
            done.append(await tree.tick_while_running())

        group.start_soon(run)
        with anyio.fail_after(WAIT):
            while breakpoints.state()[2] != 2:  # noqa: ASYNC110 - polled, as a page does
                await anyio.sleep(0.01)
        assert await anyio.to_thread.run_sync(breakpoints.resume) is True
    assert done == [NodeStatus.SUCCESS]
    assert breakpoints.state()[1:] == ([2], None)
