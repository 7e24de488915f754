"""The conformance cases recorded from BehaviorTree.CPP (``tests/conformance/cases``, see
``README.md`` there), run through aiobt's public API by ``run_aiobt.py``, on asyncio and on
trio.

A case is checked against ``expect_aiobt`` (a deliberate difference, see docs/differences.md),
else ``expect_v410``, else ``expect``. Transitions are compared too (``--strict-transitions``)
except where the runner's scripted leaves cannot reproduce BT.CPP's own leaf types; those cases
are listed in ``LEAF_KIND_TRANSITIONS`` with the reason.

The corpus is part of the repository: a missing or incomplete one fails the collection,
it is never skipped.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Final

import pytest

from tests.conformance import run_aiobt

CASES: Final = sorted(run_aiobt.CASES_DIR.glob("*.json"))
#: The number of cases vendored: fewer means files went missing.
CORPUS_SIZE: Final = 132
if len(CASES) < CORPUS_SIZE:
    raise pytest.UsageError(
        f"the conformance corpus is incomplete: {len(CASES)} cases in {run_aiobt.CASES_DIR}, "
        f"expected {CORPUS_SIZE} (restore tests/conformance/cases from git)"
    )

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


@pytest.mark.parametrize("backend", ["asyncio", "trio"])
@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_conformance_case(path: Path, backend: str) -> None:
    result: dict[str, Any] = run_aiobt.run_one(path, backend)
    assert result["diffs"] == []
    if path.stem not in LEAF_KIND_TRANSITIONS:
        assert result["transitions"] == []


def test_every_deliberate_difference_names_its_reason() -> None:
    for path in CASES:
        case = json.loads(path.read_text())
        if "expect_aiobt" in case:
            assert case.get("aiobt_reason"), path.stem


def test_the_runner_refuses_a_missing_or_empty_corpus(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run_aiobt.main([str(tmp_path / "nowhere")]) == 2
    assert "the conformance corpus is missing" in capsys.readouterr().out
    assert run_aiobt.main([str(tmp_path)]) == 2
    assert "no conformance case in" in capsys.readouterr().out
