"""``aiobt validate`` through its entry point: every error located, JSON and GitHub forms,
exit statuses, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import aiobt

from .conftest import DATA, NODES, run_aiobt


def test_validate_errors_every_error_with_line_column_and_caret() -> None:
    done = run_aiobt("validate", "errors.xml", "--nodes", NODES)
    assert done.returncode == 1
    assert done.stdout.splitlines() == [
        'File "errors.xml", line 4, column 7: error [unknown-node]: Node not recognized: Wiat '
        "(did you mean 'Wait'?)",
        '          <Wiat seconds="1"/>',
        "          ^",
        'File "errors.xml", line 5, column 29: error [script-syntax]: Expected operand (got end '
        'of input) (in <Script> code="x := 1 +")',
        '          <Script code="x := 1 +"/>',
        "                                ^",
        'File "errors.xml", line 6, column 25: error [port]: <Wait>: a port with name [speed] is '
        "found in the XML but not in the provided ports of its registered node type [Wait] "
        "(its ports: seconds)",
        '          <Wait seconds="1" speed="2"/>',
        "                            ^",
        'File "errors.xml", line 7, column 14: error [port]: <Sleep>: The port with name "msec" '
        'and value "soon" can not be converted to int (Can\'t convert string [soon] to integer)',
        '          <Sleep msec="soon"/>',
        "                 ^",
        "File \"errors.xml\", line 8, column 40: error [script-syntax]: expected ')' (got end of "
        'input) (in <AlwaysSuccess> _skipIf="a < (b")',
        '          <AlwaysSuccess _skipIf="a &lt; (b"/>',
        "                                           ^",
        'File "errors.xml", line 9, column 7: error [xml]: Can\'t find a tree with name: Nowhere',
        '          <SubTree ID="Nowhere"/>',
        "          ^",
    ]
    assert done.stderr == "6 errors in 1 file\n"


def test_validate_without_nodes_uses_the_tree_nodes_model() -> None:
    done = run_aiobt("validate", "good.xml")
    assert (done.returncode, done.stdout, done.stderr) == (0, "", "1 file: no problems\n")


def test_validate_without_nodes_or_model_says_where_registrations_come_from() -> None:
    done = run_aiobt("validate", "errors.xml", "--format", "json")
    found = json.loads(done.stdout)
    assert done.returncode == 1
    assert found[0] == {
        "filename": "errors.xml",
        "line": 4,
        "column": 7,
        "severity": "error",
        "code": "unknown-node",
        "message": "Node not recognized: Wiat; no --nodes module was given and no "
        "<TreeNodesModel> entry declares it",
        "source": '      <Wiat seconds="1"/>',
    }


def test_validate_json_lists_every_file(data: Path) -> None:
    done = run_aiobt("validate", "good.xml", "malformed.xml", "--format", "json", "--nodes", NODES)
    assert done.returncode == 1
    assert done.stderr == ""
    assert [
        (d["filename"], d["line"], d["column"], d["code"]) for d in json.loads(done.stdout)
    ] == [("malformed.xml", 4, 18, "xml")]


def test_validate_github_annotations() -> None:
    done = run_aiobt("validate", "malformed.xml", "--format", "github")
    assert done.stdout == (
        "::error file=malformed.xml,line=4,col=18,title=xml::Error parsing the XML: Opening and "
        "ending tag mismatch: Sequence line 3 and BehaviorTree\n"
    )


def test_validate_missing_file_is_an_error_of_that_file(tmp_path: Path) -> None:
    missing = tmp_path / "nope.xml"
    done = run_aiobt("validate", str(missing))
    assert done.returncode == 1
    assert done.stdout.startswith(f'File "{missing}": error [xml]: ')


def test_validate_bad_nodes_spec_exits_2() -> None:
    done = run_aiobt("validate", "good.xml", "--nodes", "no_colon")
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        "aiobt validate: error: --nodes 'no_colon': expected MODULE:FUNCTION, e.g. "
        "robot.nodes:register\n"
    )


def test_validate_nodes_module_that_does_not_import_exits_2() -> None:
    done = run_aiobt("validate", "good.xml", "--nodes", "no_such_module_x:register")
    assert done.returncode == 2
    assert done.stderr == (
        "aiobt validate: error: --nodes 'no_such_module_x:register': cannot import "
        "'no_such_module_x': No module named 'no_such_module_x'\n"
    )


def test_validate_nodes_function_missing_or_failing_exits_2() -> None:
    missing = run_aiobt("validate", "good.xml", "--nodes", "robot_nodes:nothing")
    assert missing.stderr == (
        "aiobt validate: error: --nodes 'robot_nodes:nothing': 'robot_nodes' has no attribute "
        "'nothing'\n"
    )
    failing = run_aiobt("validate", "good.xml", "--nodes", "robot_nodes:broken")
    assert failing.returncode == 2
    assert failing.stderr == (
        "aiobt validate: error: --nodes 'robot_nodes:broken' raised RegistrationError: "
        "ID [Wait] already registered\n"
    )


def test_validate_module_form_imports_from_the_current_directory() -> None:
    done = run_aiobt("validate", "good.xml", "--nodes", "robot_nodes:register")
    assert done.returncode == 0


def test_validate_without_files_is_a_usage_error() -> None:
    done = run_aiobt("validate")
    assert done.returncode == 2
    assert "the following arguments are required: FILE" in done.stderr


def test_console_script_runs_the_same_command() -> None:
    script = Path(sys.executable).with_name("aiobt")
    done = subprocess.run(
        [str(script), "validate", "good.xml"],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=DATA,
        check=False,
    )
    assert (done.returncode, done.stderr) == (0, "1 file: no problems\n")
    version = run_aiobt("--version")
    assert version.stdout == f"aiobt {aiobt.__version__}\n"
