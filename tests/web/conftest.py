"""A viewer served by uvicorn on 127.0.0.1 (a free port) in a thread with its own event loop,
and trees whose actions wait for the test: ``Gate`` nodes end when the test opens them."""

from __future__ import annotations

import struct
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import anyio
import pytest
from anyio.from_thread import BlockingPortal, start_blocking_portal

from aiobt import BehaviorTreeFactory, NodeStatus, Tree, TreeNode

uvicorn = pytest.importorskip("uvicorn")
web = pytest.importorskip("aiobt.web")

#: Seconds any wait of these tests may take before it fails.
WAIT = 20.0


@dataclass
class Gates:
    """One event per ``Gate`` node name, created in the server's loop when first used."""

    portal: BlockingPortal | None = None
    events: dict[str, anyio.Event] = field(default_factory=dict)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def event(self, name: str) -> anyio.Event:
        with self.lock:
            return self.events.setdefault(name, anyio.Event())

    def open(self, name: str) -> None:
        assert self.portal is not None
        self.portal.call(self.event(name).set)

    def factory(self) -> BehaviorTreeFactory:
        """A factory with ``Gate``: an action that ends when the test opens it."""
        factory = BehaviorTreeFactory()

        async def gate(node: TreeNode) -> None:
            await self.event(node.name).wait()

        factory.register_simple_action("Gate", gate)
        return factory


@dataclass
class Served:
    portal: BlockingPortal
    url: str
    gates: Gates
    app: Any  # a Viewer, or a Starlette app mounting one

    def run(self, tree: Tree) -> Callable[[], NodeStatus]:
        """Start ``tree.tick_while_running()`` in the server's loop; returns a function that
        waits (bounded) for its result."""
        future = self.portal.start_task_soon(tree.tick_while_running)

        def result() -> NodeStatus:
            return future.result(timeout=WAIT)

        return result


@contextmanager
def serve(app: Any, gates: Gates, close: Callable[[], None] | None = None) -> Iterator[Served]:
    """Serve ``app`` on 127.0.0.1 until the block ends; ``close`` (default ``app.close``)
    ends the viewer's streams first, so the server stops at once."""
    with start_blocking_portal("asyncio") as portal:
        gates.portal = portal
        config = uvicorn.Config(
            app,
            host="127.0.0.1",
            port=0,
            log_level="warning",
            lifespan="off",
            timeout_graceful_shutdown=1,
        )
        server = uvicorn.Server(config)
        task = portal.start_task_soon(server.serve)

        async def started() -> None:
            with anyio.fail_after(WAIT):
                while not server.started:  # noqa: ASYNC110 - uvicorn offers no event
                    await anyio.sleep(0.02)

        portal.call(started)
        port = server.servers[0].sockets[0].getsockname()[1]
        try:
            yield Served(portal, f"http://127.0.0.1:{port}/", gates, app)
        finally:
            (close or app.close)()
            server.should_exit = True
            task.result(timeout=WAIT)


#: A tree for replays: ``seq`` (index 0) ticks ``a`` (1) then ``b`` (2).
REPLAYED = """<root BTCPP_format="4" main_tree_to_execute="Replayed">
  <BehaviorTree ID="Replayed">
    <Sequence name="seq"><AlwaysSuccess name="a"/><AlwaysFailure name="b"/></Sequence>
  </BehaviorTree>
</root>"""
#: The run a crafted log records (µs since its start, node index, status): known statuses
#: at every time, unlike a real run's timestamps.
TIMELINE = (
    (100_000, 0, NodeStatus.RUNNING),
    (100_000, 1, NodeStatus.RUNNING),
    (400_000, 1, NodeStatus.SUCCESS),
    (400_000, 2, NodeStatus.RUNNING),
    (700_000, 2, NodeStatus.FAILURE),
    (700_000, 0, NodeStatus.FAILURE),
    (800_000, 1, NodeStatus.IDLE),
    (800_000, 2, NodeStatus.IDLE),
    (800_000, 0, NodeStatus.IDLE),
)


def write_log(path: Path, xml: str = REPLAYED, timeline: Sequence[Any] = TIMELINE) -> Path:
    """A ``.btlog`` of ``xml``'s tree with the given transitions (FileLogger2's layout)."""
    from aiobt.loggers.btlog import MAGIC, RECORD, VERSION
    from aiobt.xml.writer import write_tree_to_xml

    tree = BehaviorTreeFactory().create_tree_from_text(xml)
    uids = [node.uid for node in tree.iter_nodes()]
    text = write_tree_to_xml(tree, True, True).encode()
    records = b"".join(RECORD.pack(t | uids[i] << 48, int(s)) for t, i, s in timeline)
    header = MAGIC + bytes([VERSION]) + struct.pack("<i", len(text)) + text
    path.write_bytes(header + struct.pack("<q", 1_700_000_000_000_000) + records)
    return path
