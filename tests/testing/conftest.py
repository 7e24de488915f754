"""The tests of aiobt.testing run on virtual time, on asyncio (debug mode) and on trio."""

from __future__ import annotations

from aiobt.testing.pytest_plugin import virtual_anyio_backend

anyio_backend = virtual_anyio_backend(("asyncio", {"debug": True}), "trio")
