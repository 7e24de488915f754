"""Groot2Publisher: watch a running tree in Groot2, as BT.CPP's ``Groot2Publisher`` serves it
(BT.CPP src/loggers/groot2_publisher.cpp; the protocol in ``groot2_protocol.py``).

A ZeroMQ REP socket answers Groot2's requests (the tree, the statuses, the blackboards,
hooks and breakpoints, recorded transitions) and a PUB socket announces breakpoints. Both
are served by one task of the tree's scope, on the event loop itself: the sockets are
non-blocking and their file descriptor is awaited with ``anyio.wait_readable``, so it runs
on asyncio and trio alike, needs no thread, and never reads the tree while a tick is running:
it answers between ticks, or while a tick is suspended in the tree's runner
(``aiobt/_runner.py``), as it is at a breakpoint or while it waits for a coroutine action's
first step. There Groot2 sees the statuses the tick has set so far, as it may in BT.CPP,
whose publisher answers from its own thread.

Requires the ``groot`` extra: ``pip install aiobt[groot]`` (pyzmq, msgpack).
"""

from __future__ import annotations

__all__ = ("DEFAULT_PORT", "Groot2Publisher")

import contextlib
import json
import math
import os
import struct
from collections import deque
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Final

import anyio

from ..errors import LoggerError
from ..json_export import export_blackboard_to_json
from ..observers._segments import CODES_PER_NODE, Batch, Pattern
from ..observers.batch import BatchLogger, Transition
from ..status import NodeStatus
from ..xml.writer import write_tree_to_xml
from .groot2_protocol import (
    ERROR,
    REQUEST_HEADER_SIZE,
    TWO_PART_REQUESTS,
    Hook,
    HookMode,
    HookPosition,
    RequestType,
    decode_request_header,
    encode_reply_header,
    encode_request_header,
    parse_status,
    random_tree_uuid,
    status_code,
)

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

DEFAULT_PORT: Final = 1667
#: Transitions kept while recording (BT.CPP keeps the last 1,000 too).
MAX_RECORDED: Final = 1000
#: How often the server looks at the heartbeat when no request comes (seconds).
_POLL: Final = 0.05

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

_TRANSITION = struct.Struct("<HB")
#: Distinct patterns kept before they are written into the STATUS buffer anyway.
_MAX_PENDING_PATTERNS: Final = 256
#: The key of the status writes derived once per pattern.
_STATUS_WRITES: Final = "groot2-status"


class Groot2Publisher(BatchLogger):
    """Serve ``tree`` to Groot2 on ``tcp://host:port`` (REP) and ``port + 1`` (PUB).

    It binds ``127.0.0.1`` unless ``host`` says otherwise (BT.CPP binds every interface).
    It starts serving when the tree's scope is open (at once if it is) and closes with
    that scope, as BT.CPP's publisher lives as long as its tree: create one per run. The
    tree's statuses reach it in batches (``BatchLogger``), drained before each reply, so
    the tick pays little for it. When no request came for ``max_heartbeat_delay`` seconds,
    every hook is disabled and paused breakpoints are released; the next request enables
    them again.

    Args:
        tree: the tree to serve.
        port: the REP port; PUB is ``port + 1``.
        host: the address to bind (``"*"`` for every interface, as BT.CPP).
        max_heartbeat_delay: seconds without a request before the hooks are disabled.

    Raises:
        LoggerError: pyzmq or msgpack is missing, or a port cannot be bound.
    """

    def __init__(
        self,
        tree: Tree,
        port: int = DEFAULT_PORT,
        *,
        host: str = "127.0.0.1",
        max_heartbeat_delay: float = 5.0,
    ) -> None:
        try:
            import msgpack
            import zmq
        except ImportError as exc:  # pragma: no cover - the extra is installed in tests
            raise LoggerError(
                f"Groot2Publisher needs pyzmq and msgpack: pip install 'aiobt[groot]' ({exc})"
            ) from None
        self._zmq: Any = zmq
        self._msgpack: Any = msgpack
        if math.isnan(max_heartbeat_delay) or max_heartbeat_delay <= 0:
            raise ValueError(f"max_heartbeat_delay must be > 0 s (got {max_heartbeat_delay!r})")
        self.max_heartbeat_delay = max_heartbeat_delay
        self.port = port
        self.host = host
        self._xml = write_tree_to_xml(tree, True, True).encode()
        self._tree_uuid = random_tree_uuid()
        # The STATUS buffer: uid (uint16 LE) and status byte of every node, in the order of
        # the subtree instances, then of their nodes, as BT.CPP builds it.
        self._nodes: dict[int, TreeNode] = {}
        offsets: dict[int, int] = {}
        status = bytearray()
        for info in tree.subtrees:
            for node in info.nodes:
                offsets[node.uid] = len(status) + 2
                self._nodes[node.uid] = node
                status += _TRANSITION.pack(node.uid, 0)
        self._status = status
        self._offsets = offsets
        #: Distinct tick patterns not yet written into the STATUS buffer (see
        #: ``_consume_batch``), in the order of their last occurrence.
        self._patterns: dict[Pattern, None] = {}
        self._uids: Sequence[int] = ()
        self._recording = False
        self._recording_start_us = 0
        self._transitions: deque[tuple[int, int, int]] = deque(maxlen=MAX_RECORDED)
        self._hooks: dict[tuple[HookPosition, int], Hook] = {}
        #: Paused breakpoints: (position, uid) -> the event that lets the tick go on.
        self._paused: dict[tuple[HookPosition, int], anyio.Event] = {}
        self._hooks_enabled = True
        self._last_request = 0.0
        self._serving: anyio.CancelScope | None = None
        context: Any = zmq.Context.instance()
        self._server: Any = context.socket(zmq.REP)
        self._publisher: Any = context.socket(zmq.PUB)
        try:
            for sock, number in ((self._server, port), (self._publisher, port + 1)):
                sock.setsockopt(zmq.LINGER, 0)
                sock.bind(f"tcp://{host}:{number}")
        except zmq.ZMQError as exc:
            self._close_sockets()
            raise LoggerError(
                f"Groot2Publisher: cannot bind tcp://{host}:{port} and :{port + 1}: {exc}"
            ) from None
        super().__init__(tree)
        # A breakpoint pauses the tick: the tick must run where it can wait.
        self._context = tree._context
        self._context.uses_runner = True
        self._context.add_service(self)

    # -- statuses -----------------------------------------------------------------------------
    def _consume_batch(self, batch: Batch) -> None:
        # The STATUS buffer only needs each node's last status. A tick's pattern sets the same
        # bytes whenever it recurs, so only the distinct patterns are kept, in the order of
        # their last occurrence, and written into the buffer when a reply needs it: for each
        # node the last pattern that touched it wins, as it did in time.
        if self._recording:
            self._apply_patterns()
            self.consume(batch.transitions())
            return
        pending = self._patterns
        for pattern, _time in batch.segments:
            pending.pop(pattern, None)  # re-inserted: the order is that of last occurrence
            pending[pattern] = None
        self._uids = batch.uids
        if len(pending) > _MAX_PENDING_PATTERNS:
            self._apply_patterns()

    def _apply_patterns(self) -> None:
        pending = self._patterns
        if not pending:
            return
        status = self._status
        for pattern in pending:
            for offset, code in pattern.derive(_STATUS_WRITES, self._status_writes):
                status[offset] = code
        pending.clear()

    def _status_writes(self, pattern: Pattern) -> list[tuple[int, int]]:
        """The (buffer offset, status byte) of every change of ``pattern``, in order."""
        offsets = self._offsets
        uids = self._uids
        writes = []
        for code in pattern.codes:
            index, rest = divmod(code, CODES_PER_NODE)
            offset = offsets.get(uids[index])
            if offset is not None:
                previous, new = divmod(rest, 5)
                writes.append((offset, 10 + previous if new == 0 else new))
        return writes

    def _current(self) -> None:
        """Every change so far is in the STATUS buffer (and the recorded transitions)."""
        self._drain()
        self._apply_patterns()

    def consume(self, transitions: Sequence[Transition]) -> None:
        status = self._status
        offsets = self._offsets
        recording = self._recording
        start = self._recording_start_us
        for timestamp, node, previous, new in transitions:
            offset = offsets.get(node.uid)
            if offset is None:
                continue
            status[offset] = status_code(previous, new)
            if recording:
                self._transitions.append((int(timestamp * 1e6) - start, node.uid, int(new)))

    # -- serving ------------------------------------------------------------------------------
    async def serve(self) -> None:
        """The server loop (a task of the tree's scope)."""
        zmq = self._zmq
        server = self._server
        if self.closed or server.closed:  # closed before its scope opened: nothing to serve
            return
        fd = server.getsockopt(zmq.FD)
        self._last_request = anyio.current_time()
        try:
            with anyio.CancelScope() as self._serving:
                while True:
                    while server.getsockopt(zmq.EVENTS) & zmq.POLLIN:
                        frames = server.recv_multipart(zmq.NOBLOCK)
                        self._heartbeat()
                        server.send_multipart(self._reply(frames), zmq.NOBLOCK)
                    with anyio.move_on_after(_POLL):
                        await anyio.wait_readable(fd)
                    if (
                        self._hooks_enabled
                        and anyio.current_time() - self._last_request > self.max_heartbeat_delay
                    ):
                        self._enable_all_hooks(False)
        finally:
            self._serving = None
            self._end_serving()

    def _end_serving(self) -> None:
        if self.closed:
            self._close_sockets()  # close() was called while serving
        else:
            self.close()  # the scope closed

    def _heartbeat(self) -> None:
        self._last_request = anyio.current_time()
        if not self._hooks_enabled:
            self._enable_all_hooks(True)

    def _reply(self, frames: list[bytes]) -> list[bytes]:
        if len(frames[0]) != REQUEST_HEADER_SIZE:
            return [ERROR, b"wrong request header"]
        kind, unique_id = decode_request_header(frames[0])
        try:
            request = RequestType(kind)
        except ValueError:
            return [ERROR, b"Request not recognized"]
        if request is RequestType.BREAKPOINT_REACHED:
            return [ERROR, b"Request not recognized"]
        if request in TWO_PART_REQUESTS and len(frames) != 2:
            return [ERROR, b"must be 2 parts message"]
        header = encode_reply_header(kind, unique_id, self._tree_uuid)
        try:
            body = self._answer(request, frames)
        except _ErrorReply as error:
            return [ERROR, str(error).encode()]
        except Exception as exc:  # a malformed payload: the server goes on (as BT.CPP)
            return [ERROR, str(exc).encode()]
        return [header, *body]

    def _answer(self, request: RequestType, frames: list[bytes]) -> list[bytes]:
        if request is RequestType.FULLTREE:
            return [self._xml]
        if request is RequestType.STATUS:
            self._current()
            return [bytes(self._status)]
        if request is RequestType.BLACKBOARD:
            return [self._blackboards(frames[1].decode())]
        if request is RequestType.HOOK_INSERT:
            payload = json.loads(frames[1])
            for item in payload if isinstance(payload, list) else [payload]:
                self._insert_hook(Hook.from_json(item))
            return []
        if request is RequestType.HOOK_REMOVE:
            self._remove_hook(json.loads(frames[1]))
            return []
        if request is RequestType.BREAKPOINT_UNLOCK:
            self._unlock(json.loads(frames[1]))
            return []
        if request is RequestType.HOOKS_DUMP:
            dump = [hook.to_json() for hook in self._sorted_hooks()]
            return [json.dumps(dump, separators=(",", ":"), sort_keys=True).encode()]
        if request is RequestType.REMOVE_ALL_HOOKS:
            self._remove_all_hooks()
            return []
        if request is RequestType.DISABLE_ALL_HOOKS:
            self._enable_all_hooks(False)
            return []
        if request is RequestType.TOGGLE_RECORDING:
            return self._toggle_recording(frames[1])
        assert request is RequestType.GET_TRANSITIONS
        self._current()
        recorded, self._transitions = self._transitions, deque(maxlen=MAX_RECORDED)
        out = bytearray()
        for elapsed, uid, status in recorded:
            out += (elapsed & 0xFFFFFFFFFFFF).to_bytes(6, "little") + _TRANSITION.pack(uid, status)
        return [bytes(out)]

    # -- blackboards --------------------------------------------------------------------------
    def _blackboards(self, names: str) -> bytes:
        """BT.CPP 4.10's dump: the named subtree instances (the main tree by its ID), plus
        their root blackboard as ``ROOT`` when it is not their own (4.8 has no ``ROOT``)."""
        wanted = [name for name in names.split(";") if name]
        result: dict[str, object] = {}
        root_export: object = None
        root_seen: object = None
        for info in self.tree.subtrees:
            name = info.instance_name or info.tree_id
            if name not in wanted:
                continue
            if name == "ROOT":
                raise _ErrorReply(
                    "blackboard dump request uses reserved name [ROOT] together with an "
                    "external root blackboard export"
                )
            result[name] = export_blackboard_to_json(info.blackboard)
            root = info.blackboard.root()
            if root is not info.blackboard:
                if root_seen is not None and root_seen is not root:
                    raise _ErrorReply(
                        "blackboard dump request spans multiple external root blackboards"
                    )
                root_seen = root
                root_export = export_blackboard_to_json(root)
        if root_seen is not None:
            result["ROOT"] = root_export
        packed: bytes = self._msgpack.packb(dict(sorted(result.items())) if result else None)
        return packed

    # -- hooks --------------------------------------------------------------------------------
    def _sorted_hooks(self) -> list[Hook]:
        return [self._hooks[key] for key in sorted(self._hooks)]

    def _insert_hook(self, hook: Hook) -> None:
        key = (hook.position, hook.uid)
        existing = self._hooks.get(key)
        if existing is not None:
            was_breakpoint = existing.mode is HookMode.BREAKPOINT
            existing.mode, existing.desired_status = hook.mode, hook.desired_status
            existing.enabled, existing.once = hook.enabled, hook.once
            if was_breakpoint and hook.mode is HookMode.REPLACE:
                self._release(key)
            return
        node = self._nodes.get(hook.uid)
        if node is None:
            return  # BT.CPP replies success for an unknown uid, and installs nothing
        self._hooks[key] = hook
        if hook.position is HookPosition.PRE:

            def pre_tick(node: TreeNode) -> NodeStatus | None:
                return self._fire(key)

            node.set_pre_tick_function(pre_tick)
        else:

            def post_tick(node: TreeNode, status: NodeStatus) -> NodeStatus | None:
                return self._fire(key)

            node.set_post_tick_function(post_tick)

    def _remove_hook(self, request: Any) -> None:
        key = (HookPosition(int(request["position"])), int(request["uid"]))
        if key not in self._hooks:
            raise _ErrorReply("Node ID not found")
        self._drop_hook(key)

    def _drop_hook(self, key: tuple[HookPosition, int]) -> None:
        self._hooks.pop(key, None)
        self._release(key)
        node = self._nodes.get(key[1])
        if node is not None:
            if key[0] is HookPosition.PRE:
                node.set_pre_tick_function(None)
            else:
                node.set_post_tick_function(None)

    def _remove_all_hooks(self) -> None:
        for key in list(self._hooks):
            self._drop_hook(key)

    def _enable_all_hooks(self, enabled: bool) -> None:
        self._hooks_enabled = enabled
        for key, hook in self._hooks.items():
            hook.enabled = enabled
            if not enabled:
                self._release(key)

    def _unlock(self, request: Any) -> None:
        key = (HookPosition(int(request["position"])), int(request["uid"]))
        hook = self._hooks.get(key)
        if hook is None:
            raise _ErrorReply("Node ID not found")
        try:
            status = parse_status(request["desired_status"])
        except ValueError:
            status = SKIPPED
        hook.desired_status = status if status in (SUCCESS, FAILURE) else SKIPPED
        hook.once = bool(request["remove_when_done"])
        self._release(key)

    def _release(self, key: tuple[HookPosition, int]) -> None:
        paused = self._paused.pop(key, None)
        if paused is not None:
            paused.set()

    def _fire(self, key: tuple[HookPosition, int]) -> NodeStatus | None:
        """A hook's node is being ticked (inside the tick): announce it, then replace its
        status, or pause the tick until Groot2 unlocks it."""
        hook = self._hooks.get(key)
        if hook is None or not hook.enabled:
            return None  # the real tick runs
        self._announce(hook.uid)
        if hook.mode is HookMode.BREAKPOINT:
            runner = self._context.runner
            if runner.in_worker():
                released = self._paused[key] = anyio.Event()
                runner.wait(released.wait())
            if not self._hook_enabled(hook):  # released by heartbeat loss, DISABLE_ALL_HOOKS
                return None
        status = hook.desired_status
        if hook.once:
            self._drop_hook(key)
        return status if status in (SUCCESS, FAILURE) else None

    @staticmethod
    def _hook_enabled(hook: Hook) -> bool:
        # A function, not an attribute test: the flag changes while the tick waits.
        return hook.enabled

    def _announce(self, uid: int) -> None:
        header = encode_request_header(
            RequestType.BREAKPOINT_REACHED, int.from_bytes(os.urandom(4), "little")
        )
        # No subscriber keeping up: the announcement is dropped, as in BT.CPP.
        with contextlib.suppress(self._zmq.ZMQError):
            self._publisher.send_multipart([header, str(uid).encode()], self._zmq.NOBLOCK)

    # -- recording ----------------------------------------------------------------------------
    def _toggle_recording(self, command: bytes) -> list[bytes]:
        if command == b"start":
            self._current()
            now_us = int(self._context.observer_time() * 1e6)
            self._recording_start_us = now_us
            self._transitions.clear()
            self._recording = True
            return [str(now_us).encode()]
        if command == b"stop":
            self._current()
            self._recording = False
        return []

    # -- lifecycle ----------------------------------------------------------------------------
    def close(self) -> None:
        """Stop serving: hooks removed (paused breakpoints released), sockets closed."""
        if self.closed:
            return
        self._context.remove_service(self)
        self._remove_all_hooks()
        super().close()
        serving = self._serving
        if serving is not None:
            serving.cancel()  # the serving task closes the sockets as it ends
        else:
            self._close_sockets()

    def _close_sockets(self) -> None:
        for sock in (self._server, self._publisher):
            if not sock.closed:
                sock.close(linger=0)


class _ErrorReply(Exception):
    """Answered as an error reply with this message."""
