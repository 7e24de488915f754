"""The conformance cases recorded from BehaviorTree.CPP (``../shared/conformance/cases``), run
through aiobt's public API by the shared runner, on asyncio and on trio.

A case is checked against ``expect_aiobt`` (a deliberate difference, see docs/differences.md),
else ``expect_v410``, else ``expect``. Transitions are compared too (``--strict-transitions``)
except where the runner's scripted leaves cannot reproduce BT.CPP's own leaf types; those cases
are listed in ``LEAF_KIND_TRANSITIONS`` with the reason.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType
from typing import Any, Final

import pytest

SHARED: Final = Path(__file__).resolve().parents[2].parent / "shared" / "conformance"
CASES: Final = sorted((SHARED / "cases").glob("*.json")) if SHARED.is_dir() else []

#: Cases whose recorded transitions show BT.CPP's SimpleActionNode (IDLE->RUNNING->SUCCESS)
#: for a `sync_action` leaf, which the runner builds as a SyncActionNode (IDLE->SUCCESS), or
#: which end with an exception (aiobt halts the tree first: docs/differences.md). Statuses,
#: blackboards and leaf counters are still compared for them.
LEAF_KIND_TRANSITIONS: Final = frozenset(
    {
        "entry_updates_initialized",
        "entry_updates_update_twice",
        "if_then_else_false_branch",
        "leaf_sync_action_running_error",
        "pre_issue533_skip_chain",
        "pre_skip_subtree",
        "reactive_sequence_skipped_child_no_skip",
        "set_blackboard_into_subtree_remap",
        "subtree_autoremap_false_explicit_issue592",
        "tick_error_leaf_after_running",
        "while_do_else_condition_running",
    }
)


def _runner() -> ModuleType:
    spec = importlib.util.spec_from_file_location("run_aiobt", SHARED / "run_aiobt.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def runner() -> ModuleType:
    if not CASES:
        pytest.skip(f"the shared conformance corpus is not beside the checkout ({SHARED})")
    return _runner()


@pytest.mark.parametrize("backend", ["asyncio", "trio"])
@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_conformance_case(runner: ModuleType, path: Path, backend: str) -> None:
    result: dict[str, Any] = runner.run_one(path, backend)
    assert result["diffs"] == []
    if path.stem not in LEAF_KIND_TRANSITIONS:
        assert result["transitions"] == []


def test_every_deliberate_difference_names_its_reason() -> None:
    for path in CASES:
        case = json.loads(path.read_text())
        if "expect_aiobt" in case:
            assert case.get("aiobt_reason"), path.stem
