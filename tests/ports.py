"""Free loopback ports for the tests that serve Groot2 (REP on a port, PUB on the next)."""

from __future__ import annotations

import socket


def free_port_pair() -> int:
    """A port p with p and p + 1 free on 127.0.0.1 (the REP and PUB ports)."""
    for _ in range(50):
        with socket.socket() as first:
            first.bind(("127.0.0.1", 0))
            port = first.getsockname()[1]
            if port >= 65535:
                continue
            with socket.socket() as second:
                try:
                    second.bind(("127.0.0.1", port + 1))
                except OSError:
                    continue
            return int(port)
    raise RuntimeError("no two consecutive free ports on 127.0.0.1")
