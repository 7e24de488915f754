"""The test suite's own requirements, checked before anything is collected.

pyproject.toml configures pytest for this suite (``timeout``, ``anyio_mode``, strict
markers and config). In an environment without the ``test`` extra, pytest would fail with
"Unknown config option: timeout" or with import errors deep in collection; this says what is
missing and how to install it instead.
"""

from __future__ import annotations

import importlib.util

import pytest

#: What ``pip install -e '.[test]'`` brings that pytest needs: (distribution, how to detect it).
_PLUGINS = {"pytest-timeout": "timeout", "anyio": "anyio"}
_MODULES = {"trio": "trio", "hypothesis": "hypothesis"}


def pytest_configure(config: pytest.Config) -> None:
    missing = [
        name for name, plugin in _PLUGINS.items() if not config.pluginmanager.hasplugin(plugin)
    ]
    missing += [
        name for name, module in _MODULES.items() if importlib.util.find_spec(module) is None
    ]
    if missing:
        raise pytest.UsageError(
            f"aiobt's test suite needs {', '.join(missing)}: install the test requirements "
            "with `pip install -e '.[test]'` (`make test` sets up .venv with them)"
        )
