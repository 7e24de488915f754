"""Every ``examples/*.py`` (except ``_*.py``) runs as a script, prints its key lines, and prints
exactly the same thing when its ``main()`` runs on trio: examples never rot, their output is
deterministic and does not depend on the backend."""

from __future__ import annotations

import functools
import importlib.util
import subprocess
import sys
from collections.abc import Callable, Coroutine
from pathlib import Path
from typing import Any, cast

import anyio
import pytest

EXAMPLES_DIR = Path(__file__).resolve().parent.parent / "examples"
EXAMPLES = sorted(p for p in EXAMPLES_DIR.glob("*.py") if not p.name.startswith("_"))

#: The hang guard of an example run as a script (interpreter start-up included): they take
#: well under a second; their speed is not what these tests check.
SCRIPT_TIMEOUT = 60.0

#: What each example must print (each string must appear in its output).
KEY_LINES: dict[str, tuple[str, ...]] = {
    "demo.py": (
        "OpenDoor                  IDLE -> RUNNING",
        "MoveBase                  RUNNING -> SUCCESS",
        "    result       = 0.0  (OK)",
        "MoveBase                  RUNNING -> FAILURE",
        "    result       = 1.0  (ERROR)",
    ),
    "door_skip_if.py": (
        "IsDoorClosed              IDLE -> SUCCESS",
        "IsDoorClosed              IDLE -> FAILURE",
        "--> SUCCESS, door_closed=False",
    ),
    "move_base_post_conditions.py": (
        "--> SUCCESS, result='0'",
        "--> FAILURE, result='-1'",
        "--> SUCCESS, result=0.0",
        "--> FAILURE, result=-1.0",
        "as the enum: <MoveResult.OK: 0>",
        "as the enum: <MoveResult.ERROR: -1>",
    ),
    "error_codes.py": (
        "--> SUCCESS, error_code=OK",
        "    (ClearPath...)",
        "--> SUCCESS, error_code=BLOCKED",
        "    (RequestHelp...)",
        "--> SUCCESS, error_code=UNREACHABLE",
        "ReturnToDock              IDLE -> SUCCESS",
    ),
    "landing_states.py": (
        "    altitude  0.0 m",
        "--> SUCCESS, state=LANDED, altitude=0.0",
        "Repeat                    RUNNING -> SUCCESS",
    ),
    "battery_precondition.py": (
        "--> SUCCESS, aborted=False",
        "MoveToGoal                IDLE -> SUCCESS",
        "MoveToGoal                RUNNING -> IDLE",
        "    MoveToGoal: cancelled, stopping the wheels",
        "--> SKIPPED, aborted=True",
    ),
}


def _sections(output: str) -> dict[str, str]:
    """The output split on its ``== title`` lines: title -> the lines below it."""
    sections: dict[str, str] = {}
    title = ""
    for line in output.splitlines(keepends=True):
        if line.startswith("== "):
            title = line[3:].strip()
            sections[title] = ""
        elif title:
            sections[title] += line
    return sections


@functools.cache
def _run_script(path: Path) -> str:
    """The standard output of ``python <path>`` (run once per test session)."""
    completed = subprocess.run(
        [sys.executable, str(path)],
        capture_output=True,
        text=True,
        timeout=SCRIPT_TIMEOUT,
        check=False,
        cwd=EXAMPLES_DIR.parent,
    )
    assert completed.returncode == 0, completed.stderr
    assert completed.stderr == ""
    return completed.stdout


def _load_main(path: Path) -> Callable[[], Coroutine[Any, Any, None]]:
    spec = importlib.util.spec_from_file_location(f"aiobt_example_{path.stem}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return cast("Callable[[], Coroutine[Any, Any, None]]", module.main)


def test_every_example_has_key_lines() -> None:
    """A new example must say here what it prints."""
    assert sorted(p.name for p in EXAMPLES) == sorted(KEY_LINES)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Run as a script (on asyncio): exit code 0, the key lines; then ``main()`` on trio
    prints the same output, line for line."""
    output = _run_script(path)
    for line in KEY_LINES.get(path.name, ()):
        assert line in output, f"{path.name} did not print {line!r}:\n{output}"

    main = _load_main(path)
    capsys.readouterr()
    anyio.run(main, backend="trio")
    assert capsys.readouterr().out == output


def test_door_skip_if_does_not_open_an_open_door() -> None:
    """With ``door_closed=False``, ``_skipIf`` keeps OpenDoor from being ticked at all."""
    sections = _sections(_run_script(EXAMPLES_DIR / "door_skip_if.py"))
    skipped = sections['new approach: <OpenDoor _skipIf="!door_closed"/>, door_closed=False']
    assert "OpenDoor" not in skipped
    assert "PassThroughDoor           RUNNING -> SUCCESS" in skipped
    opened = sections['new approach: <OpenDoor _skipIf="!door_closed"/>, door_closed=True']
    assert "OpenDoor                  RUNNING -> SUCCESS" in opened


def test_battery_conditions_are_checked_at_different_times() -> None:
    """Precondition waits for the charge, halts the action when the battery drops and starts
    it again once charged; ``_successIf`` never waits; ``_while`` halts the running action."""
    output = _run_script(EXAMPLES_DIR / "battery_precondition.py")
    sections = list(_sections(output).values())
    assert len(sections) == 4
    precondition, success_if_low, success_if_ok, while_ = sections

    charged = "[monitor] battery charged"
    low = "[monitor] battery low"
    # 1. waits for the charge, is halted by the drop, starts over once charged again.
    assert precondition.index(charged) < precondition.index("MoveToGoal                IDLE")
    halted = precondition.index("MoveToGoal: cancelled, stopping the wheels")
    assert precondition.index(low) < halted
    again = precondition.index("[monitor] battery charged again")
    assert halted < again < precondition.index("MoveToGoal: step 4/4")
    assert precondition.rstrip().endswith("--> SUCCESS, aborted=False")
    # 2. does not wait: the action starts before the charge.
    assert success_if_low.index("MoveToGoal: step 1/4") < success_if_low.index(charged)
    assert "MoveToGoal: step 4/4" in success_if_low
    # 3. charged at the start: the action is skipped with SUCCESS, never run.
    assert "MoveToGoal: step" not in success_if_ok
    assert "MoveToGoal                IDLE -> SUCCESS" in success_if_ok
    # 4. halted when the battery runs low: cancelled, _onHalted ran, the tree is SKIPPED.
    assert "MoveToGoal: step 3/4" not in while_
    assert while_.index(low) < while_.index("MoveToGoal                RUNNING -> IDLE")
    assert while_.rstrip().endswith("--> SKIPPED, aborted=True")
