"""The viewer's ASGI application (Starlette): the page, its script and style, the trees' JSON,
a Server-Sent Events stream of status changes and blackboards, and, only when created with
``writable=True``, blackboard writes."""

from __future__ import annotations

__all__ = ("Viewer",)

import json
from collections.abc import AsyncIterator
from importlib import resources
from typing import TYPE_CHECKING, Final

import anyio
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import JSONResponse, Response, StreamingResponse
from starlette.routing import Route

from ..errors import BehaviorTreeError
from .feed import TreeFeed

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


def _static(name: str) -> bytes:
    return resources.files("aiobt.web").joinpath("static").joinpath(name).read_bytes()


def _event(kind: str, data: object) -> str:
    return f"event: {kind}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"


class Viewer:
    """An ASGI app showing trees live; mount it in any ASGI service.

    Args:
        trees: the trees to show, one section each.
        writable: allow writing blackboard entries from the page (``False``: read-only).
        title: the page's title.

    Example::

        app = Starlette(routes=[Mount("/bt", app=aiobt.web.viewer(tree))])
    """

    def __init__(self, *trees: Tree, writable: bool = False, title: str = "aiobt viewer") -> None:
        self.writable = writable
        self.title = title
        self._feeds: list[TreeFeed] = []
        self._generation = 0  # +1 whenever trees are added or removed
        self._closing = False
        for tree in trees:
            self.add_tree(tree)
        self._app = Starlette(
            routes=[
                Route("/", self._page),
                *(Route(f"/static/{name}", self._asset) for name in _STATIC[1:]),
                Route("/api/trees", self._trees),
                Route("/api/trees/{tree:int}/blackboard", self._blackboard, methods=["GET"]),
                Route("/api/trees/{tree:int}/blackboard", self._write, methods=["POST"]),
                Route("/api/events", self._events),
            ]
        )

    # -- trees --------------------------------------------------------------------------------
    def add_tree(self, tree: Tree, label: str | None = None) -> None:
        """Show one more tree (pages already open reload their trees)."""
        self._feeds.append(TreeFeed(tree, label))
        self._generation += 1

    def remove_tree(self, tree: Tree) -> None:
        """Stop showing ``tree``."""
        for feed in [f for f in self._feeds if f.tree is tree]:
            feed.close()
            self._feeds.remove(feed)
        self._generation += 1

    def close(self) -> None:
        """End every open event stream and stop recording the trees (a server shutting down
        then does not wait for the pages)."""
        self._closing = True
        for feed in self._feeds:
            feed.close()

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
                "generation": self._generation,
                "trees": [feed.structure() for feed in self._feeds],
            }
        )

    def _feed(self, request: Request) -> TreeFeed | None:
        index: int = request.path_params["tree"]
        return self._feeds[index] if 0 <= index < len(self._feeds) else None

    async def _blackboard(self, request: Request) -> Response:
        feed = self._feed(request)
        if feed is None:
            return JSONResponse({"error": "no such tree"}, status_code=404)
        return JSONResponse(feed.blackboards())

    async def _write(self, request: Request) -> Response:
        if not self.writable:
            return JSONResponse(
                {"error": "this viewer is read-only: create it with viewer(..., writable=True)"},
                status_code=403,
            )
        feed = self._feed(request)
        if feed is None:
            return JSONResponse({"error": "no such tree"}, status_code=404)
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

    async def _events(self, request: Request) -> Response:
        return StreamingResponse(
            self._stream(),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
        )

    async def _stream(self) -> AsyncIterator[str]:
        """Full state first, then coalesced changes; blackboards when they change."""
        generation = self._generation
        seqs: list[int] = []
        boards: list[str] = []
        yield "retry: 1000\n\n"
        for index, feed in enumerate(self._feeds):
            seq, state = feed.state()
            seqs.append(seq)
            yield _event("state", {"tree": index, "full": True, "nodes": state})
        since_board = since_beat = anyio.current_time()
        boards = [""] * len(self._feeds)
        first = True
        while not self._closing:
            if self._generation != generation:
                yield _event("trees", {"generation": self._generation})
                return  # the page reloads its trees and opens a new stream
            for index, feed in enumerate(self._feeds):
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
                    text = json.dumps(feed.blackboards(), separators=(",", ":"))
                    if text != boards[index]:
                        boards[index] = text
                        yield f'event: blackboard\ndata: {{"tree":{index},"scopes":{text}}}\n\n'
            first = False
            if now - since_beat >= HEARTBEAT_INTERVAL:
                since_beat = now
                yield ": keep-alive\n\n"
            await anyio.sleep(POLL_INTERVAL)


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
