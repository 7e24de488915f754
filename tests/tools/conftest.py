"""Helpers of the tool tests: run the ``aiobt`` command through its entry point."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent.parent / "data" / "tools"
NODES = f"{DATA / 'robot_nodes.py'}:register"
#: Seconds one command may take before the test fails (they take well under one).
TIMEOUT = 60


def run_aiobt(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``python -m aiobt ARGS`` in a subprocess, with its output captured."""
    env = {**os.environ, "PYTHONIOENCODING": "utf-8", "COLUMNS": "100"}
    return subprocess.run(
        [sys.executable, "-m", "aiobt", *args],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        cwd=cwd or DATA,
        env=env,
        check=False,
    )


@pytest.fixture
def data() -> Path:
    return DATA
