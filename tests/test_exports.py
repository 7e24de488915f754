"""The public surface: ``aiobt.__all__`` is sorted, complete and importable."""

from __future__ import annotations

import importlib

import pytest

import aiobt

PUBLIC_MODULES = [
    "aiobt",
    "aiobt.blackboard",
    "aiobt.convert",
    "aiobt.errors",
    "aiobt.factory",
    "aiobt.json_export",
    "aiobt.loggers",
    "aiobt.observers",
    "aiobt.ports",
    "aiobt.script",
    "aiobt.status",
    "aiobt.substitution",
    "aiobt.testing",
    "aiobt.tree",
    "aiobt.xml.writer",
]


def test_all_is_sorted() -> None:
    assert list(aiobt.__all__) == sorted(aiobt.__all__)


@pytest.mark.parametrize("module_name", PUBLIC_MODULES)
def test_every_name_in_all_exists(module_name: str) -> None:
    module = importlib.import_module(module_name)
    for name in module.__all__:
        assert hasattr(module, name), f"{module_name}.{name}"


def test_every_public_class_and_error_is_exported() -> None:
    exported = set(aiobt.__all__)
    for name in dir(aiobt.errors):
        if name.endswith("Error") and not name.startswith("_"):
            assert name in exported, name
    for name in ("BehaviorTreeFactory", "Tree", "Blackboard", "NodeStatus", "StatusChangeLogger"):
        assert name in exported
