"""The viewer's HTTP side against a real uvicorn on 127.0.0.1: page and assets, the trees'
JSON, the event stream, blackboard reads and (only when writable) writes, mounting."""

from __future__ import annotations

import json
from collections.abc import Iterator

import httpx
import pytest

from aiobt import NodeStatus
from aiobt.testing import wrap_main

from .conftest import WAIT, Gates, Served, serve, web

MAIN = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="mission">
      <Script code="speed := 1.5; label := 'go'"/>
      <Gate name="first"/>
      <SubTree ID="Dock" goal="{speed}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Dock"><Gate name="second"/></BehaviorTree>
</root>"""


def events(response: httpx.Response, limit: int = 200) -> Iterator[tuple[str, dict[str, object]]]:
    """``(event, data)`` of a Server-Sent Events stream, at most ``limit`` of them."""
    kind = ""
    count = 0
    for line in response.iter_lines():
        if line.startswith("event: "):
            kind = line[7:]
        elif line.startswith("data: "):
            yield kind, json.loads(line[6:])
            count += 1
            if count >= limit:
                return


def _client(served: Served) -> httpx.Client:
    return httpx.Client(base_url=served.url, timeout=WAIT)


def test_page_assets_and_trees() -> None:
    gates = Gates()
    factory = gates.factory()
    first = factory.create_tree_from_text(MAIN)
    second = factory.create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
    app = web.viewer(first, second, title="Robots & <co>")
    with serve(app, gates) as served, _client(served) as client:
        page = client.get("")
        assert "<title>Robots &amp; &lt;co&gt;</title>" in page.text
        assert client.get("static/viewer.js").headers["content-type"].startswith("text/javascript")
        assert client.get("static/viewer.css").headers["content-type"].startswith("text/css")
        data = client.get("api/trees").json()
        assert data["writable"] is False
        assert [t["label"] for t in data["trees"]] == ["Main", "MainTree"]
        nodes = data["trees"][0]["nodes"]
        assert [(n["id"], n["kind"], n["children"]) for n in nodes] == [
            ("Sequence", "Control", [1, 2, 3]),
            ("Script", "Action", []),
            ("Gate", "Action", []),
            ("SubTree", "SubTree", [4]),
            ("Gate", "Action", []),
        ]
        assert nodes[3]["subtree"] == "Dock"
        assert nodes[1]["ports"] == {"code": ["speed := 1.5; label := 'go'", "input"]}
        assert client.get("api/trees/5/blackboard").status_code == 404


def test_stream_sends_the_state_then_each_change() -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with serve(web.viewer(tree), gates) as served, _client(served) as client:
        result = served.run(tree)
        with client.stream("GET", "api/events") as response:
            assert response.headers["content-type"].startswith("text/event-stream")
            stream = events(response)
            statuses: dict[int, str] = {}
            boards: list[object] = []
            for kind, data in stream:
                if kind == "state":
                    statuses.update({i: s for i, s, _ in data["nodes"]})  # type: ignore[attr-defined]
                elif kind == "blackboard":
                    boards.append(data["scopes"])
                if statuses.get(2) == "RUNNING" and boards:
                    break
            assert boards[-1][0]["entries"] == {"label": "go", "speed": 1.5}  # type: ignore[index]
            served.gates.open("first")
            for kind, data in stream:
                if kind == "state":
                    statuses.update({i: s for i, s, _ in data["nodes"]})  # type: ignore[attr-defined]
                if statuses.get(4) == "RUNNING":
                    break
            assert statuses[2] == "SUCCESS"
            served.gates.open("second")
            for kind, data in stream:
                if kind == "state":
                    last = {i: (s, was) for i, s, was in data["nodes"]}  # type: ignore[attr-defined]
                    statuses.update({i: s for i, (s, _) in last.items()})
                    if last.get(0) == ("IDLE", "SUCCESS"):
                        break
            assert result() is NodeStatus.SUCCESS


def test_writes_refused_unless_writable() -> None:
    gates = Gates()
    app = web.viewer(gates.factory().create_tree_from_text(MAIN))
    with serve(app, gates) as served, _client(served) as client:
        refused = client.post("api/trees/0/blackboard", json={"key": "x", "value": 1})
        assert (refused.status_code, refused.json()) == (
            403,
            {"error": "this viewer is read-only: create it with viewer(..., writable=True)"},
        )


def test_writable_viewer_writes_and_checks_types() -> None:
    gates = Gates()
    tree = gates.factory().create_tree_from_text(MAIN)
    with serve(web.viewer(tree, writable=True), gates) as served, _client(served) as client:
        result = served.run(tree)
        assert client.post("api/trees/0/blackboard", json={"key": "n", "value": 3}).json() == {
            "ok": True
        }
        sub = client.post("api/trees/0/blackboard", json={"key": "m", "value": [1], "scope": 1})
        assert sub.json() == {"ok": True}
        scopes = client.get("api/trees/0/blackboard").json()
        assert scopes[0]["entries"]["n"] == 3
        assert scopes[1] == {"scope": "Dock::4", "tree": "Dock", "entries": {"m": [1]}}
        bad = client.post("api/trees/0/blackboard", content=b"{")
        assert (bad.status_code, bad.json()) == (400, {"error": "the body must be JSON"})
        shape = client.post("api/trees/0/blackboard", json=["n", 3])
        assert shape.status_code == 400
        scope = client.post("api/trees/0/blackboard", json={"key": "n", "value": 3, "scope": 9})
        assert (scope.status_code, scope.json()) == (400, {"error": "no blackboard scope 9"})
        clash = client.post("api/trees/0/blackboard", json={"key": "n", "value": "three"})
        assert clash.status_code == 409
        assert "three" in clash.json()["error"]
        served.gates.open("first")
        served.gates.open("second")
        assert result() is NodeStatus.SUCCESS


def test_mounted_under_a_prefix() -> None:
    from starlette.applications import Starlette
    from starlette.routing import Mount

    gates = Gates()
    viewer = web.viewer(gates.factory().create_tree_from_text(MAIN))
    app = Starlette(routes=[Mount("/bt", app=viewer)])
    with serve(app, gates, viewer.close) as served, _client(served) as client:
        assert client.get("bt", follow_redirects=True).url.path == "/bt/"
        assert 'href="static/viewer.css"' in client.get("bt/").text
        assert client.get("bt/static/viewer.js").status_code == 200
        assert client.get("bt/api/trees").json()["trees"][0]["label"] == "Main"


def test_adding_a_tree_tells_open_pages() -> None:
    gates = Gates()
    factory = gates.factory()
    viewer = web.viewer(factory.create_tree_from_text(MAIN))
    with serve(viewer, gates) as served, _client(served) as client:
        with client.stream("GET", "api/events") as response:
            stream = events(response)
            assert next(stream)[0] == "state"
            extra = factory.create_tree_from_text(wrap_main("<AlwaysSuccess/>"))
            served.portal.call(viewer.add_tree, extra, "extra")
            kinds = [kind for kind, _ in stream]
            assert kinds[-1] == "trees"
        assert [t["label"] for t in client.get("api/trees").json()["trees"]] == ["Main", "extra"]


@pytest.mark.parametrize("value", [float("nan"), 2**60, "x" * 3000, object()])
def test_jsonable_values(value: object) -> None:
    from aiobt.web.feed import jsonable

    out = jsonable(value)
    json.dumps(out)
    if isinstance(value, str):
        assert len(out) == 2001
