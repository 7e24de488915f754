"""The Groot2 publisher against BT.CPP 4.8.2's (behaviortreepy): the same tree at the same
tick on both engines, the same requests from one Groot2-like client, the replies compared.

Every socket is on 127.0.0.1; every request waits at most ``TIMEOUT_MS`` for its reply and
every wait for a tick or a message is bounded by ``anyio.fail_after``. The client's blocking
calls run in a worker thread, so the aiobt publisher (a task on the event loop) serves them.
"""

from __future__ import annotations

import functools
import json
import select
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import anyio
import anyio.to_thread
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.loggers.groot2 import Groot2Publisher
from tests.ports import free_port_pair

zmq = pytest.importorskip("zmq")
msgpack = pytest.importorskip("msgpack")

TIMEOUT_MS = 3000

XML = """
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="root_seq">
      <Script code="counter:=0; value:=3; label:='hi'"/>
      <SubTree ID="Child" name="child_named" value="{counter}"/>
      <SubTree ID="Child"/>
      <Work name="work"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <Sequence>
      <ScriptCondition code="true"/>
      <AlwaysSuccess/>
    </Sequence>
  </BehaviorTree>
</root>
"""
#: The uid of ``work`` (depth-first, SubTrees expanded where they stand).
WORK_UID = 11


class Client:
    """A Groot2-like client: REQ on ``port``, SUB on ``port + 1`` (loopback, bounded)."""

    def __init__(self, port: int) -> None:
        context = zmq.Context.instance()
        self.req = context.socket(zmq.REQ)
        self.sub = context.socket(zmq.SUB)
        for sock in (self.req, self.sub):
            sock.setsockopt(zmq.LINGER, 0)
            sock.setsockopt(zmq.RCVTIMEO, TIMEOUT_MS)
            sock.setsockopt(zmq.SNDTIMEO, TIMEOUT_MS)
        self.req.connect(f"tcp://127.0.0.1:{port}")
        self.sub.setsockopt(zmq.SUBSCRIBE, b"")
        self.sub.connect(f"tcp://127.0.0.1:{port + 1}")
        self._next_id = 1

    def request(self, kind: bytes, *payload: bytes) -> list[bytes]:
        self._next_id += 1
        return self.raw(struct.pack("<BcI", 2, kind, self._next_id), *payload)

    def raw(self, *frames: bytes) -> list[bytes]:
        self.req.send_multipart(list(frames))
        reply: list[bytes] = self.req.recv_multipart()
        if len(reply[0]) == 22:
            assert reply[0][:1] == b"\x02"
            assert struct.unpack("<I", reply[0][2:6])[0] == self._next_id or len(frames[0]) != 6
        return reply

    def breakpoint_reached(self) -> list[bytes]:
        message: list[bytes] = self.sub.recv_multipart()
        return message

    def close(self) -> None:
        self.req.close(linger=0)
        self.sub.close(linger=0)


# -- the two engines --------------------------------------------------------------------------
class BtcppSide:
    """The tree on BT.CPP 4.8.2 with its Groot2Publisher; ``Work`` stays RUNNING (stateful)."""

    def __init__(self, bt: Any, port: int, heartbeat_ms: int | None = None) -> None:
        running = bt.NodeStatus.RUNNING
        factory = bt.BehaviorTreeFactory()
        factory.register_simple_stateful_action(
            "Work", lambda node: running, lambda node: running, lambda node: None
        )
        factory.register_behavior_tree_from_text(XML)
        self.tree = factory.create_tree("MainTree")
        self.publisher = bt.Groot2Publisher(self.tree, port)
        if heartbeat_ms is not None:
            self.publisher.set_max_heartbeat_delay(heartbeat_ms)
        self.client = Client(port)

    def tick(self) -> str:
        return str(self.tree.tick_exactly_once()).rsplit(".", 1)[-1]

    def close(self) -> None:
        self.client.close()
        del self.publisher


def make_aiobt_tree() -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> bool:
        await anyio.sleep_forever()
        return True

    factory.register_simple_action("Work", work)
    factory.register_behavior_tree_from_text(XML)
    return factory.create_tree("MainTree")


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


@pytest.fixture
def btcpp(bt: Any) -> Iterator[BtcppSide]:
    side = BtcppSide(bt, free_port_pair())
    yield side
    side.close()


def publish(tree: aiobt.Tree, **options: Any) -> tuple[Groot2Publisher, int]:
    """A publisher on a free port pair (another process may take a port between the probe
    and the bind: a few tries, bounded)."""
    for _ in range(20):
        port = free_port_pair()
        try:
            return Groot2Publisher(tree, port, **options), port
        except aiobt.errors.LoggerError:
            continue
    raise RuntimeError("no free port pair for the publisher")


async def settle_subscriptions() -> None:
    """ZeroMQ's subscriptions reach a PUB socket a moment after the SUB connects (the "slow
    joiner"): a message published before that is lost. 0.2 s is ample on loopback."""
    await anyio.sleep(0.2)


async def ask(client: Client, kind: bytes, *payload: bytes) -> list[bytes]:
    return await anyio.to_thread.run_sync(client.request, kind, *payload)


def tree_shape(xml: bytes) -> list[Any]:
    """The ``<BehaviorTree>`` elements as (tag, sorted attributes, children), recursively:
    FULLTREE compared modulo attribute order and the model list."""

    def shape(element: ET.Element) -> Any:
        return (element.tag, sorted(element.attrib.items()), [shape(child) for child in element])

    root = ET.fromstring(xml)
    return [shape(child) for child in root if child.tag == "BehaviorTree"]


def numbers_as_floats(value: Any) -> Any:
    """Blackboard JSON with every number as a float: BT.CPP 4.8 stores ``counter:=0`` as an
    int, 4.10 and aiobt as a double."""
    if isinstance(value, dict):
        return {key: numbers_as_floats(item) for key, item in value.items()}
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return value


def hook(uid: int, mode: int, status: str, position: int = 0, once: bool = False) -> bytes:
    return json.dumps(
        {
            "uid": uid,
            "mode": mode,
            "desired_status": status,
            "position": position,
            "once": once,
            "enabled": True,
        }
    ).encode()


# -- the tests ----------------------------------------------------------------------------------
@pytest.mark.oracle
async def test_fulltree_status_and_blackboard_match_btcpp(btcpp: BtcppSide) -> None:
    tree = make_aiobt_tree()
    _, port = publish(tree)
    ours = Client(port)
    await settle_subscriptions()
    try:
        async with tree:
            assert await tree.tick_exactly_once() is NodeStatus.RUNNING
            assert btcpp.tick() == "RUNNING"

            theirs_tree = await ask(btcpp.client, b"T")
            mine_tree = await ask(ours, b"T")
            assert len(mine_tree) == len(theirs_tree) == 2
            assert tree_shape(mine_tree[1]) == tree_shape(theirs_tree[1])
            assert mine_tree[0][:2] == theirs_tree[0][:2] == b"\x02T"

            theirs_status = await ask(btcpp.client, b"S")
            mine_status = await ask(ours, b"S")
            assert mine_status[1] == theirs_status[1]

            names = b"MainTree;child_named;Child::7"
            theirs_bb = msgpack.unpackb((await ask(btcpp.client, b"B", names))[1])
            mine_bb = msgpack.unpackb((await ask(ours, b"B", names))[1])
            # 4.10 adds the subtrees' root blackboard as ROOT (4.8.2 does not): we follow 4.10.
            assert numbers_as_floats(mine_bb.pop("ROOT")) == numbers_as_floats(mine_bb["MainTree"])
            assert numbers_as_floats(mine_bb) == numbers_as_floats(theirs_bb)
            assert msgpack.unpackb((await ask(ours, b"B", b"nothing"))[1]) is None
    finally:
        ours.close()


@pytest.mark.oracle
async def test_error_replies_match_btcpp(btcpp: BtcppSide) -> None:
    tree = make_aiobt_tree()
    _, port = publish(tree)
    ours = Client(port)
    unknown_hook = json.dumps({"uid": 99, "position": 0}).encode()
    unlock = json.dumps(
        {"uid": 99, "position": 0, "desired_status": "SUCCESS", "remove_when_done": True}
    ).encode()
    try:
        async with tree:
            for frames in (
                [b"12"],  # a header of the wrong size
                [struct.pack("<BcI", 2, b"Q", 5)],  # an unknown type
                [struct.pack("<BcI", 2, b"B", 6)],  # BLACKBOARD without its second part
                [struct.pack("<BcI", 2, b"R", 7), unknown_hook],
                [struct.pack("<BcI", 2, b"U", 8), unlock],
            ):
                theirs = await anyio.to_thread.run_sync(
                    functools.partial(btcpp.client.raw, *frames)
                )
                mine = await anyio.to_thread.run_sync(functools.partial(ours.raw, *frames))
                assert mine == theirs
                assert mine[0] == b"error"
            # A malformed hook is an error reply, and the server goes on (BT.CPP 4.8.2
            # aborts the process on it, so it is not sent there; 4.10 replies an error).
            broken = await ask(ours, b"I", b"{not json")
            assert broken[0] == b"error"
            assert len((await ask(ours, b"S"))[0]) == 22
    finally:
        ours.close()


@pytest.mark.oracle
async def test_replace_hook_and_recorded_transitions_match_btcpp(btcpp: BtcppSide) -> None:
    tree = make_aiobt_tree()
    _, port = publish(tree)
    ours = Client(port)
    await settle_subscriptions()
    try:
        async with tree:
            assert await tree.tick_exactly_once() is NodeStatus.RUNNING
            assert btcpp.tick() == "RUNNING"
            for client in (btcpp.client, ours):
                started = await ask(client, b"r", b"start")
                assert started[1].isdigit() and len(started[1]) == 16
                await ask(client, b"I", hook(WORK_UID, 1, "SUCCESS"))
            dumps = [json.loads((await ask(c, b"D"))[1]) for c in (btcpp.client, ours)]
            assert dumps[0] == dumps[1]
            assert btcpp.tick() == "SUCCESS"
            assert (await tree.tick_exactly_once()) is NodeStatus.SUCCESS
            announced = [
                await anyio.to_thread.run_sync(c.breakpoint_reached) for c in (btcpp.client, ours)
            ]
            assert [frames[1] for frames in announced] == [str(WORK_UID).encode()] * 2
            assert [len(frames[0]) for frames in announced] == [6, 6]
            recorded = []
            for client in (btcpp.client, ours):
                payload = (await ask(client, b"t"))[1]
                assert len(payload) % 9 == 0
                recorded.append(
                    [struct.unpack_from("<HB", payload, i + 6) for i in range(0, len(payload), 9)]
                )
                assert (await ask(client, b"t"))[1] == b""  # drained
            assert recorded[1] == recorded[0]
            assert (await ask(ours, b"S"))[1] == (await ask(btcpp.client, b"S"))[1]
    finally:
        ours.close()


class BtcppProcess:
    """``_btcpp_groot_server.py`` in a subprocess (its breakpoints block the GIL)."""

    def __init__(self) -> None:
        root = Path(__file__).resolve().parents[2]
        for _ in range(10):  # a port taken meanwhile makes BT.CPP throw: try another
            port = free_port_pair()
            self.process = subprocess.Popen(
                [sys.executable, "-m", "tests.loggers._btcpp_groot_server", str(port)],
                cwd=root,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                text=True,
            )
            try:
                if self.readline(10) == "ready":
                    break
            except (TimeoutError, ValueError):
                pass
            self.close_pipes()
        else:
            raise RuntimeError("BT.CPP's publisher found no free port pair")
        self.client = Client(port)

    def close_pipes(self) -> None:
        self.process.kill()
        self.process.wait(10)
        for pipe in (self.process.stdin, self.process.stdout):
            if pipe is not None:
                pipe.close()

    def send(self, command: str) -> None:
        assert self.process.stdin is not None
        self.process.stdin.write(command + "\n")
        self.process.stdin.flush()

    def readline(self, timeout: float) -> str:
        """The next line, waiting at most ``timeout`` seconds."""
        stdout = self.process.stdout
        assert stdout is not None
        ready, _, _ = select.select([stdout], [], [], timeout)
        if not ready:
            raise TimeoutError(f"BT.CPP printed nothing for {timeout} s")
        return stdout.readline().strip()

    def close(self) -> None:
        self.client.close()
        self.close_pipes()


@pytest.mark.oracle
async def test_a_breakpoint_pauses_the_tick_without_blocking_the_loop(bt: Any) -> None:
    """A BREAKPOINT hook on ``work``: the tick stops there on both engines (BT.CPP in a
    process of its own); aiobt's event loop goes on meanwhile (a heartbeat task counts, the
    publisher answers STATUS, the same bytes as BT.CPP's); unlocking with SUCCESS ends the
    tick with SUCCESS on both."""
    theirs = BtcppProcess()
    tree = make_aiobt_tree()
    _, port = publish(tree)
    ours = Client(port)
    await settle_subscriptions()
    unlock = json.dumps(
        {"uid": WORK_UID, "position": 0, "desired_status": "SUCCESS", "remove_when_done": True}
    ).encode()
    try:
        async with tree, anyio.create_task_group() as group:
            theirs.send("tick")
            assert await anyio.to_thread.run_sync(theirs.readline, 10) == "RUNNING"
            assert await tree.tick_exactly_once() is NodeStatus.RUNNING
            for client in (theirs.client, ours):
                await ask(client, b"I", hook(WORK_UID, 0, "SUCCESS"))
            mine: list[NodeStatus] = []
            ticked = anyio.Event()
            beats = 0

            async def heartbeat() -> None:
                nonlocal beats
                while True:
                    beats += 1
                    await anyio.sleep(0.005)

            async def tick() -> None:
                mine.append(await tree.tick_exactly_once())
                ticked.set()

            group.start_soon(heartbeat)
            theirs.send("tick")
            group.start_soon(tick)
            with anyio.fail_after(5):
                for client in (theirs.client, ours):
                    reached = await anyio.to_thread.run_sync(client.breakpoint_reached)
                    assert reached[1] == str(WORK_UID).encode()
            before = beats
            await anyio.sleep(0.1)
            assert beats > before  # the loop runs while the tick is paused
            assert mine == []
            assert (await ask(ours, b"S"))[1] == (await ask(theirs.client, b"S"))[1]
            for client in (theirs.client, ours):
                await ask(client, b"U", unlock)
            with anyio.fail_after(5):
                await ticked.wait()
            assert await anyio.to_thread.run_sync(theirs.readline, 10) == "SUCCESS"
            assert mine == [NodeStatus.SUCCESS]
            assert json.loads((await ask(ours, b"D"))[1]) == []  # removed when done
            assert json.loads((await ask(theirs.client, b"D"))[1]) == []
            group.cancel_scope.cancel()
    finally:
        ours.close()
        theirs.close()


async def test_losing_the_heartbeat_releases_a_paused_breakpoint() -> None:
    """No request for ``max_heartbeat_delay``: every hook is disabled and the paused tick
    goes on with the real tick; the next request enables the hooks again."""
    tree = make_aiobt_tree()
    _, port = publish(tree, max_heartbeat_delay=0.3)
    ours = Client(port)
    try:
        async with tree:
            assert await tree.tick_exactly_once() is NodeStatus.RUNNING
            await ask(ours, b"I", hook(WORK_UID, 0, "SUCCESS"))
            with anyio.fail_after(5):
                # Paused, then released by the lost heartbeat: the real tick runs (RUNNING).
                assert await tree.tick_exactly_once() is NodeStatus.RUNNING
            dump = json.loads((await ask(ours, b"D"))[1])
            assert [item["enabled"] for item in dump] == [True]  # the request re-enabled it
    finally:
        ours.close()


async def test_the_publisher_binds_loopback_and_closes_with_the_scope() -> None:
    tree = make_aiobt_tree()
    publisher, _ = publish(tree)
    endpoint = publisher._server.getsockopt(zmq.LAST_ENDPOINT).decode()
    assert endpoint.startswith("tcp://127.0.0.1:")
    async with tree:
        await tree.tick_exactly_once()
    assert publisher.closed
    assert publisher._server.closed and publisher._publisher.closed


async def test_a_port_in_use_is_a_clear_error() -> None:
    first, port = publish(make_aiobt_tree())
    try:
        with pytest.raises(aiobt.errors.LoggerError, match="cannot bind"):
            Groot2Publisher(make_aiobt_tree(), port)
    finally:
        first.close()
