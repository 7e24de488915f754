"""``aiobt lint`` through its entry point: each rule, --disable, bad input."""

from __future__ import annotations

import json

from .conftest import NODES, run_aiobt


def _codes(stdout: str) -> list[tuple[int, int, str]]:
    return [(d["line"], d["column"], d["code"]) for d in json.loads(stdout)]


def test_lint_reports_every_rule() -> None:
    done = run_aiobt("lint", "lint.xml", "--format", "json")
    assert done.returncode == 1
    assert _codes(done.stdout) == [
        (5, 42, "assignment-in-precondition"),
        (6, 29, "unwritten-key"),
        (9, 9, "unreachable-child"),
        (11, 43, "undeclared-subtree-port"),
        (12, 26, "undeclared-subtree-port"),
        (19, 11, "unwritten-key"),
        (24, 5, "unused-model"),
    ]


def test_lint_text_messages() -> None:
    done = run_aiobt("lint", "lint.xml", "--disable", "unwritten-key,undeclared-subtree-port")
    assert done.stdout.splitlines() == [
        'File "lint.xml", line 5, column 42: warning [assignment-in-precondition]: <Wait> '
        "_skipIf=\"armed = true\" assigns to 'armed' with '=': a pre-condition only tests "
        "(did you mean '=='?)",
        '          <Wait seconds="0.1" _skipIf="armed = true"/>',
        "                                             ^",
        'File "lint.xml", line 9, column 9: warning [unreachable-child]: <Move> never runs: '
        "<AlwaysSuccess> at line 8 always succeeds, so the Fallback stops there",
        '            <Move target="{goal}"/>',
        "            ^",
        'File "lint.xml", line 24, column 5: warning [unused-model]: the <TreeNodesModel> entry '
        '<Action ID="Unused"> is unused: no tree uses it',
        '        <Action ID="Unused"/>',
        "        ^",
    ]
    assert done.stderr == "3 warnings in 1 file\n"


def test_lint_unwritten_and_undeclared_messages() -> None:
    done = run_aiobt("lint", "lint.xml", "--format", "json")
    messages = [d["message"] for d in json.loads(done.stdout)]
    assert messages[1] == (
        "<Move> reads the key [speed] through port [speed], but nothing in tree 'Main' writes "
        "it (unless the application sets it before the run, the read fails)"
    )
    assert messages[3:5] == [
        '<SubTree ID="Dock"> passes the port [extra], which the <TreeNodesModel> entry of '
        "SubTree 'Dock' does not declare (its ports: station)",
        "<SubTree ID=\"Park\"> passes the port [spot], but tree 'Park' never uses that key",
    ]


def test_lint_clean_file_exits_0() -> None:
    done = run_aiobt("lint", "good.xml", "--nodes", NODES)
    assert (done.returncode, done.stdout, done.stderr) == (0, "", "1 file: no problems\n")


def test_lint_includes_load_errors() -> None:
    done = run_aiobt("lint", "errors.xml", "--nodes", NODES, "--format", "json")
    assert done.returncode == 1
    assert {d["severity"] for d in json.loads(done.stdout)} == {"error"}


def test_lint_unknown_rule_exits_2() -> None:
    done = run_aiobt("lint", "lint.xml", "--disable", "spelling")
    assert done.returncode == 2
    assert done.stderr == (
        "aiobt lint: error: unknown rule(s) spelling; the rules: assignment-in-precondition, "
        "unwritten-key, unreachable-child, unused-model, undeclared-subtree-port\n"
    )
