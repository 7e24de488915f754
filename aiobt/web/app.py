"""The viewer's ASGI application (Starlette): the page, its script and style, the trees' JSON,
a Server-Sent Events stream of status changes, blackboards and pauses, the statuses of a
replayed ``.btlog`` at any time, and, only when created with that permission, blackboard
writes (``writable=True``) and breakpoints (``breakpoints=True``)."""

from __future__ import annotations

__all__ = ("Viewer",)

import json
from collections.abc import AsyncIterator, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import anyio
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import JSONResponse, Response, StreamingResponse
from starlette.routing import Route

from ..errors import BehaviorTreeError
from .breakpoints import Breakpoints
from .feed import TreeFeed
from .replay import ReplayFeed

if TYPE_CHECKING:
    from starlette.types import Receive, Scope, Send

    from ..tree import Tree

#: Seconds between two looks at the trees for a stream: changes are sent coalesced, so a
#: tree ticking thousands of times a second costs each viewer a few messages a second.
POLL_INTERVAL: Final = 0.1
#: Blackboards are copied at most this often per stream.
BLACKBOARD_INTERVAL: Final = 0.5
#: A comment line this often keeps proxies from closing an idle stream.
HEARTBEAT_INTERVAL: Final = 15.0
_STATIC: Final = ("index.html", "viewer.js", "viewer.css")
_MEDIA: Final = {".html": "text/html", ".js": "text/javascript", ".css": "text/css"}
_READ_ONLY: Final = "this viewer is read-only: create it with viewer(..., writable=True)"
_NO_BREAKPOINTS: Final = (
    "this viewer sets no breakpoints: create it with viewer(..., breakpoints=True)"
)
_A_REPLAY: Final = "tree {index} is a replay of a log: it does not run"


def _static(name: str) -> bytes:
    return resources.files("aiobt.web").joinpath("static").joinpath(name).read_bytes()


def _event(kind: str, data: object) -> str:
    return f"event: {kind}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"


def _error(message: str, status: int) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


class Viewer:
    """An ASGI app showing trees live; mount it in any ASGI service.

    Args:
        trees: the trees to show, one section each.
        writable: allow writing blackboard entries from the page (``False``: read-only).
        title: the page's title.
        logs: ``.btlog`` files to replay, one section each after the trees, with a time
            slider.
        breakpoints: allow setting breakpoints from the page (``False``: none); the trees'
            ticks then run in their runner, so that they can pause. Serve the viewer in the
            trees' event loop (as ``aiobt run --web`` does) to set breakpoints.

    Raises:
        LoggerError: a log cannot be read.

    Example::

        app = Starlette(routes=[Mount("/bt", app=aiobt.web.viewer(tree))])
    """

    def __init__(
        self,
        *trees: Tree,
        writable: bool = False,
        title: str = "aiobt viewer",
        logs: Sequence[str | Path] = (),
        breakpoints: bool = False,
    ) -> None:
        self.writable = writable
        self.breakpoints = breakpoints
        self.title = title
        self._feeds: list[TreeFeed | ReplayFeed] = []
        self._breakpoints: dict[int, Breakpoints] = {}  # by id() of the feed
        self._generation = 0  # +1 whenever trees are added or removed
        self._closing = False
        for tree in trees:
            self.add_tree(tree)
        for log in logs:
            self.add_log(log)
        self._app = Starlette(
            routes=[
                Route("/", self._page),
                *(Route(f"/static/{name}", self._asset) for name in _STATIC[1:]),
                Route("/api/trees", self._trees),
                Route("/api/trees/{tree:int}/blackboard", self._blackboard, methods=["GET"]),
                Route("/api/trees/{tree:int}/blackboard", self._write, methods=["POST"]),
                Route("/api/trees/{tree:int}/replay", self._replay),
                Route("/api/trees/{tree:int}/breakpoints", self._breakpoint_state),
                Route(
                    "/api/trees/{tree:int}/breakpoints/{node:int}",
                    self._breakpoint,
                    methods=["PUT", "DELETE"],
                ),
                Route("/api/trees/{tree:int}/continue", self._continue, methods=["POST"]),
                Route("/api/events", self._events),
            ]
        )

    # -- trees --------------------------------------------------------------------------------
    def add_tree(self, tree: Tree, label: str | None = None) -> None:
        """Show one more tree (pages already open reload their trees)."""
        feed = TreeFeed(tree, label)
        if self.breakpoints:
            self._breakpoints[id(feed)] = Breakpoints(tree)
        self._feeds.append(feed)
        self._generation += 1

    def add_log(self, path: str | Path, label: str | None = None) -> None:
        """Show the run a ``.btlog`` file recorded, with a time slider.

        Raises:
            LoggerError: the file cannot be read, or is not a FileLogger2 log.
        """
        self._feeds.append(ReplayFeed(path, label))
        self._generation += 1

    def remove_tree(self, tree: Tree) -> None:
        """Stop showing ``tree`` (a tick paused at a breakpoint goes on)."""
        for feed in [f for f in self._feeds if isinstance(f, TreeFeed) and f.tree is tree]:
            self._close_feed(feed)
            self._feeds.remove(feed)
        self._generation += 1

    def _close_feed(self, feed: TreeFeed | ReplayFeed) -> None:
        if isinstance(feed, TreeFeed):
            feed.close()
            breakpoints = self._breakpoints.pop(id(feed), None)
            if breakpoints is not None:
                breakpoints.close()

    def close(self) -> None:
        """End every open event stream, stop recording the trees and remove their
        breakpoints (a server shutting down then does not wait for the pages, nor a tree for
        a page that will not say "continue")."""
        self._closing = True
        for feed in self._feeds:
            self._close_feed(feed)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        await self._app(scope, receive, send)

    # -- routes -------------------------------------------------------------------------------
    async def _page(self, request: Request) -> Response:
        page = _static("index.html").decode().replace("{{title}}", _html(self.title))
        return Response(page, media_type="text/html")

    async def _asset(self, request: Request) -> Response:
        name = request.url.path.rsplit("/", 1)[-1]
        return Response(_static(name), media_type=_MEDIA["." + name.rsplit(".", 1)[-1]])

    async def _trees(self, request: Request) -> Response:
        return JSONResponse(
            {
                "title": self.title,
                "writable": self.writable,
                "breakpoints": self.breakpoints,
                "generation": self._generation,
                "trees": [feed.structure() for feed in self._feeds],
            }
        )

    def _feed(self, request: Request) -> TreeFeed | ReplayFeed | None:
        index: int = request.path_params["tree"]
        return self._feeds[index] if 0 <= index < len(self._feeds) else None

    def _live(self, request: Request) -> TreeFeed | JSONResponse:
        """The live tree the request names, or the error response to send."""
        feed = self._feed(request)
        if feed is None:
            return _error("no such tree", 404)
        if isinstance(feed, ReplayFeed):
            return _error(_A_REPLAY.format(index=request.path_params["tree"]), 409)
        return feed

    async def _blackboard(self, request: Request) -> Response:
        feed = self._feed(request)
        if feed is None:
            return _error("no such tree", 404)
        return JSONResponse(feed.blackboards() if isinstance(feed, TreeFeed) else [])

    async def _write(self, request: Request) -> Response:
        if not self.writable:
            return _error(_READ_ONLY, 403)
        feed = self._live(request)
        if isinstance(feed, JSONResponse):
            return feed
        try:
            body = await request.json()
        except ValueError:
            return JSONResponse({"error": "the body must be JSON"}, status_code=400)
        if (
            not isinstance(body, dict)
            or not isinstance(body.get("key"), str)
            or "value" not in body
        ):
            return JSONResponse(
                {"error": 'expected {"key": "...", "value": ..., "scope": 0}'}, status_code=400
            )
        scope = body.get("scope", 0)
        scopes = feed.tree.subtrees
        if not isinstance(scope, int) or not 0 <= scope < len(scopes):
            return JSONResponse({"error": f"no blackboard scope {scope!r}"}, status_code=400)
        try:
            scopes[scope].blackboard.set(body["key"], body["value"])
        except BehaviorTreeError as error:
            return JSONResponse({"error": str(error)}, status_code=409)
        return JSONResponse({"ok": True})

    async def _replay(self, request: Request) -> Response:
        """``?t=µs``: every node's status at that time of the replayed run."""
        feed = self._feed(request)
        if feed is None:
            return _error("no such tree", 404)
        if not isinstance(feed, ReplayFeed):
            return _error(f"tree {request.path_params['tree']} is live: it has no replay", 409)
        text = request.query_params.get("t", "0")
        try:
            time_us = int(text)
        except ValueError:
            return _error(f"t must be microseconds since the log's start (got {text!r})", 400)
        time_us = min(max(time_us, 0), feed.duration_us)
        return JSONResponse({"time_us": time_us, "nodes": feed.state_at(time_us)})

    def _debugger(self, request: Request) -> Breakpoints | JSONResponse:
        """The breakpoints of the live tree the request names, or the error response."""
        if not self.breakpoints:
            return _error(_NO_BREAKPOINTS, 403)
        feed = self._live(request)
        if isinstance(feed, JSONResponse):
            return feed
        return self._breakpoints[id(feed)]

    async def _breakpoint_state(self, request: Request) -> Response:
        debugger = self._debugger(request)
        if isinstance(debugger, JSONResponse):
            return debugger
        return JSONResponse(_breakpoint_json(debugger))

    async def _breakpoint(self, request: Request) -> Response:
        """PUT sets a breakpoint on the node, DELETE removes it."""
        debugger = self._debugger(request)
        if isinstance(debugger, JSONResponse):
            return debugger
        node: int = request.path_params["node"]
        if not 0 <= node < len(debugger):
            return _error(f"tree {request.path_params['tree']} has no node {node}", 404)
        if request.method == "PUT":
            debugger.set(node)
        else:
            debugger.clear(node)
        return JSONResponse(_breakpoint_json(debugger))

    async def _continue(self, request: Request) -> Response:
        debugger = self._debugger(request)
        if isinstance(debugger, JSONResponse):
            return debugger
        if not debugger.resume():
            return _error("the tree is not paused at a breakpoint", 409)
        return JSONResponse({"ok": True})

    async def _events(self, request: Request) -> Response:
        return StreamingResponse(
            self._stream(),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
        )

    async def _stream(self) -> AsyncIterator[str]:
        """Full state first, then coalesced changes; blackboards and pauses when they change.
        A replay sends nothing: its page asks for the time it shows."""
        generation = self._generation
        seqs: list[int] = []
        boards: list[str] = []
        pauses = [-1] * len(self._feeds)
        yield "retry: 1000\n\n"
        for index, feed in enumerate(self._feeds):
            seq, state = feed.state() if isinstance(feed, TreeFeed) else (0, [])
            seqs.append(seq)
            if isinstance(feed, TreeFeed):
                yield _event("state", {"tree": index, "full": True, "nodes": state})
        since_board = since_beat = anyio.current_time()
        boards = [""] * len(self._feeds)
        first = True
        while not self._closing:
            if self._generation != generation:
                yield _event("trees", {"generation": self._generation})
                return  # the page reloads its trees and opens a new stream
            for index, feed in enumerate(self._feeds):
                if not isinstance(feed, TreeFeed):
                    continue
                debugger = self._breakpoints.get(id(feed))
                if debugger is not None and debugger.version != pauses[index]:
                    told = _breakpoint_json(debugger)
                    pauses[index] = told["version"]
                    yield _event("breakpoints", {"tree": index, **told})
                changes = feed.changes(seqs[index])
                full = changes is None
                seq, nodes = feed.state() if changes is None else changes
                seqs[index] = seq
                if nodes:
                    yield _event("state", {"tree": index, "full": full, "nodes": nodes})
            now = anyio.current_time()
            if first or now - since_board >= BLACKBOARD_INTERVAL:
                since_board = now
                for index, feed in enumerate(self._feeds):
                    if not isinstance(feed, TreeFeed):
                        continue
                    text = json.dumps(feed.blackboards(), separators=(",", ":"))
                    if text != boards[index]:
                        boards[index] = text
                        yield f'event: blackboard\ndata: {{"tree":{index},"scopes":{text}}}\n\n'
            first = False
            if now - since_beat >= HEARTBEAT_INTERVAL:
                since_beat = now
                yield ": keep-alive\n\n"
            await anyio.sleep(POLL_INTERVAL)


def _breakpoint_json(debugger: Breakpoints) -> dict[str, Any]:
    """What replies and the stream say of a tree's breakpoints. ``version`` grows with every
    change: a page shows the newest state it was given, whichever came first (a reply to
    its own request, or the stream)."""
    version, nodes, paused = debugger.state()
    return {"breakpoints": nodes, "paused": paused, "version": version}


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
