"""The example programs of examples/, loaded as modules (their ``main()`` is not run)."""

from __future__ import annotations

__all__ = ("EXAMPLES_DIR", "load_example")

import functools
import importlib.util
from pathlib import Path
from types import ModuleType

EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "examples"


@functools.cache
def load_example(name: str) -> ModuleType:
    """``examples/<name>.py`` as a module."""
    path = EXAMPLES_DIR / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"aiobt_testing_example_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
