"""Every async test in this folder runs on virtual time, on asyncio and on trio.

This one line is all a project needs (aiobt's pytest plugin loads by itself):
"""

from __future__ import annotations

from aiobt.testing.pytest_plugin import virtual_anyio_backend

anyio_backend = virtual_anyio_backend()
