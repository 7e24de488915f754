"""Groot2's wire protocol (protocol 2), byte for byte: headers, request types, hooks, the
status and transition buffers (BT.CPP include/behaviortree_cpp/loggers/groot2_protocol.h).

Pure data and encoding: no sockets, no tree. ``groot2.py`` serves it.
"""

from __future__ import annotations

__all__ = (
    "ERROR",
    "PROTOCOL_ID",
    "REPLY_HEADER_SIZE",
    "REQUEST_HEADER_SIZE",
    "Hook",
    "HookMode",
    "HookPosition",
    "RequestType",
    "decode_request_header",
    "encode_reply_header",
    "encode_request_header",
    "random_tree_uuid",
    "status_code",
)

import enum
import os
import struct
from dataclasses import dataclass
from typing import Any, Final

from ..status import NodeStatus

PROTOCOL_ID: Final = 2
REQUEST_HEADER_SIZE: Final = 6
REPLY_HEADER_SIZE: Final = 22
#: The first frame of an error reply (which has no header).
ERROR: Final = b"error"

_REQUEST = struct.Struct("<BcI")


class RequestType(bytes, enum.Enum):
    """The request types, as the character that travels in the header."""

    FULLTREE = b"T"
    STATUS = b"S"
    BLACKBOARD = b"B"
    HOOK_INSERT = b"I"
    HOOK_REMOVE = b"R"
    #: Sent by the server on the PUB socket when a hook fires; never requested.
    BREAKPOINT_REACHED = b"N"
    BREAKPOINT_UNLOCK = b"U"
    HOOKS_DUMP = b"D"
    REMOVE_ALL_HOOKS = b"A"
    DISABLE_ALL_HOOKS = b"X"
    TOGGLE_RECORDING = b"r"
    GET_TRANSITIONS = b"t"


#: The requests that carry a second frame.
TWO_PART_REQUESTS: Final = frozenset(
    {
        RequestType.BLACKBOARD,
        RequestType.HOOK_INSERT,
        RequestType.HOOK_REMOVE,
        RequestType.BREAKPOINT_UNLOCK,
        RequestType.TOGGLE_RECORDING,
    }
)


def encode_request_header(request: RequestType, unique_id: int) -> bytes:
    """Protocol byte, type character, unique id (uint32 LE): 6 bytes."""
    return _REQUEST.pack(PROTOCOL_ID, request.value, unique_id)


def decode_request_header(frame: bytes) -> tuple[bytes, int]:
    """``(type character, unique id)`` of a 6-byte request header (the protocol byte is not
    checked, as in BT.CPP)."""
    _protocol, kind, unique_id = _REQUEST.unpack(frame)
    return kind, unique_id


def encode_reply_header(kind: bytes, unique_id: int, tree_uuid: bytes) -> bytes:
    """Protocol 2, the request's type and id echoed, the 16-byte tree id: 22 bytes."""
    return _REQUEST.pack(PROTOCOL_ID, kind, unique_id) + tree_uuid


def random_tree_uuid() -> bytes:
    """16 random bytes with the variant and version bits of a v4 UUID, as BT.CPP makes the
    tree id once per server start."""
    raw = bytearray(os.urandom(16))
    raw[8] = (raw[8] & 0xBF) | 0x80
    raw[6] = (raw[6] & 0x4F) | 0x40
    return bytes(raw)


def status_code(previous: NodeStatus, status: NodeStatus) -> int:
    """The status byte of the STATUS buffer: the status, or ``10 + previous`` for a change
    back to IDLE (11 halted while RUNNING, 12 after SUCCESS, 13 after FAILURE)."""
    if status is NodeStatus.IDLE:
        return 10 + int(previous)
    return int(status)


class HookMode(enum.IntEnum):
    #: Pause the tick until Groot2 unlocks the node.
    BREAKPOINT = 0
    #: Return ``desired_status`` at once (fault injection).
    REPLACE = 1


class HookPosition(enum.IntEnum):
    PRE = 0
    POST = 1


_HOOK_KEYS: Final = ("desired_status", "enabled", "mode", "once", "position", "uid")


@dataclass
class Hook:
    """One hook on one node, as Groot2 sends and dumps it."""

    uid: int
    position: HookPosition
    mode: HookMode
    desired_status: NodeStatus
    enabled: bool = True
    once: bool = False

    @classmethod
    def from_json(cls, value: Any) -> Hook:
        """A hook from Groot2's JSON; every key is required.

        Raises:
            ValueError: a key is missing or has the wrong type or value.
        """
        if not isinstance(value, dict):
            raise ValueError(f"a hook must be a JSON object (got {value!r})")
        missing = [key for key in _HOOK_KEYS if key not in value]
        if missing:
            raise ValueError(f"hook without the key(s) {', '.join(missing)}: {value!r}")
        return cls(
            uid=_int(value, "uid"),
            position=HookPosition(_int(value, "position")),
            mode=HookMode(_int(value, "mode")),
            desired_status=parse_status(value["desired_status"]),
            enabled=_bool(value, "enabled"),
            once=_bool(value, "once"),
        )

    def to_json(self) -> dict[str, object]:
        return {
            "desired_status": self.desired_status.name,
            "enabled": self.enabled,
            "mode": int(self.mode),
            "once": self.once,
            "position": int(self.position),
            "uid": self.uid,
        }


def parse_status(text: object) -> NodeStatus:
    """A status name as Groot2 writes it (``"SUCCESS"``...).

    Raises:
        ValueError: not one of the five names.
    """
    if isinstance(text, str) and text in NodeStatus.__members__:
        return NodeStatus[text]
    raise ValueError(f"Cannot convert this to NodeStatus: {text!r}")


def _int(value: dict[str, Any], key: str) -> int:
    item = value[key]
    if not isinstance(item, int) or isinstance(item, bool):
        raise ValueError(f"hook key '{key}' must be an integer (got {item!r})")
    return item


def _bool(value: dict[str, Any], key: str) -> bool:
    item = value[key]
    if not isinstance(item, bool):
        raise ValueError(f"hook key '{key}' must be true or false (got {item!r})")
    return item
