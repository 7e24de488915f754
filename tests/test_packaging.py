"""Packaging as a user project sees it: type checkers find an editable install of aiobt.

A project that depends on ``pip install -e path/to/aiobt`` and runs ``mypy --strict`` must
find aiobt and its ``py.typed``. setuptools' default editable install is an import hook that
type checkers cannot follow ("Cannot find implementation or library stub"); aiobt's
``package-dir`` makes it a plain path entry instead (pyproject.toml). The check runs mypy in
a subprocess from a folder outside the project, against this interpreter's environment, as
the user's CI would.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import aiobt

PROJECT = Path(__file__).resolve().parents[1]

USER_CODE = """\
import aiobt


async def mission(factory: aiobt.BehaviorTreeFactory) -> aiobt.NodeStatus:
    tree = factory.create_tree_from_text("<root BTCPP_format='4'/>")
    async with tree:
        return await tree.tick_once()


status: aiobt.NodeStatus = aiobt.NodeStatus.SUCCESS
wrong: str = aiobt.NodeStatus.SUCCESS
"""


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """This interpreter with ``args``, in ``cwd``, without path overrides from the caller."""
    env = dict(os.environ)
    for name in ("MYPYPATH", "PYTHONPATH"):
        env.pop(name, None)
    return subprocess.run(
        [sys.executable, *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_aiobt_is_imported_from_this_checkout() -> None:
    """The premise: the suite runs against an (editable) install of this very folder."""
    assert Path(aiobt.__file__).resolve().parent == PROJECT / "aiobt"


def test_mypy_strict_in_a_user_project_finds_aiobt(tmp_path: Path) -> None:
    pytest.importorskip("mypy")
    (tmp_path / "mission.py").write_text(USER_CODE)
    cache = str(tmp_path / ".mypy_cache")
    result = _run(
        ["-m", "mypy", "--strict", "--no-error-summary", "--cache-dir", cache, "mission.py"],
        tmp_path,
    )
    # Exactly one error, the deliberate one: aiobt was found, typed, and checked.
    assert result.stdout.splitlines() == [
        "mission.py:11: error: Incompatible types in assignment (expression has type "
        '"NodeStatus", variable has type "str")  [assignment]'
    ], result.stdout + result.stderr


def test_pytest_without_the_test_requirements_says_what_to_install() -> None:
    """``-p no:timeout`` stands for a venv without pytest-timeout: instead of "Unknown config
    option: timeout" (pyproject.toml sets it, ``--strict-config`` refuses it), the root
    conftest names what is missing and the command that installs it."""
    result = _run(["-m", "pytest", "-p", "no:timeout", "-q", "tests/test_convert.py"], PROJECT)
    assert result.returncode == pytest.ExitCode.USAGE_ERROR, result.stdout + result.stderr
    assert result.stderr.strip() == (
        "ERROR: aiobt's test suite needs pytest-timeout: install the test requirements with "
        "`pip install -e '.[test]'` (`make test` sets up .venv with them)"
    )


_IMPORTED_DISTRIBUTIONS = """\
import importlib.metadata, json, sys, sysconfig
before = set(sys.modules)  # what site loaded (setuptools' .pth hook, for one)
import aiobt
stdlib = sysconfig.get_paths()["stdlib"]
owners = importlib.metadata.packages_distributions()
found = set()
for name, module in list(sys.modules.items()):
    if name in before:
        continue
    top = name.partition(".")[0]
    origin = getattr(module, "__file__", None) or ""
    if top in sys.stdlib_module_names or top == "aiobt" or origin.startswith(stdlib):
        continue
    found.update(owners.get(top, []))
print(json.dumps(sorted(found)))
"""


def _required_closure(distribution: str) -> set[str]:
    """``distribution`` and what its requirements without extras need, transitively."""
    seen: set[str] = set()
    todo = [distribution]
    while todo:
        name = re.split(r"[<>=!~;\[ ]", todo.pop(), maxsplit=1)[0].strip().lower()
        name = name.replace("_", "-")
        if name in seen:
            continue
        seen.add(name)
        try:
            requires = importlib.metadata.requires(name) or []
        except importlib.metadata.PackageNotFoundError:
            continue
        todo.extend(r for r in requires if "extra ==" not in r)
    return seen


def test_import_aiobt_needs_only_its_declared_dependencies() -> None:
    """``import aiobt`` in a fresh interpreter loads no distribution that a plain
    ``pip install aiobt`` would not bring (sniffio came only through the test extra's trio)."""
    result = _run(["-c", _IMPORTED_DISTRIBUTIONS], PROJECT)
    assert result.returncode == 0, result.stderr
    imported = {name.lower().replace("_", "-") for name in json.loads(result.stdout)}
    assert imported - _required_closure("aiobt") == set()
