"""``aiobt model`` through its entry point: the TreeNodesModel of the --nodes registrations,
with and without the built-in nodes, to stdout or a file, and its bad input."""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from aiobt import BehaviorTreeFactory

from .conftest import DATA, NODES, run_aiobt


def _expected(include_builtin: bool) -> str:
    import importlib.util

    spec = importlib.util.spec_from_file_location("_robot_nodes", DATA / "robot_nodes.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    factory = BehaviorTreeFactory()
    module.register(factory)
    return factory.write_tree_nodes_model_xml(include_builtin)


def test_model_writes_the_palette_of_the_registered_nodes() -> None:
    done = run_aiobt("model", "--nodes", NODES)
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout.rstrip("\n") == _expected(False).rstrip("\n")
    models = etree.fromstring(done.stdout.encode()).find("TreeNodesModel")
    assert models is not None
    assert [(m.tag, m.get("ID")) for m in models] == [
        ("Action", "Boom"),
        ("Action", "Measure"),
        ("Action", "Wait"),
        ("Action", "WaitFile"),
    ]
    wait = models[2]
    assert [(p.tag, p.get("name"), p.get("type")) for p in wait] == [
        ("input_port", "seconds", "double")
    ]


def test_model_include_builtin_adds_the_builtin_nodes() -> None:
    done = run_aiobt("model", "--nodes", NODES, "--include-builtin")
    assert done.returncode == 0, done.stderr
    assert done.stdout.rstrip("\n") == _expected(True).rstrip("\n")
    models = etree.fromstring(done.stdout.encode()).find("TreeNodesModel")
    assert models is not None
    ids = {m.get("ID") for m in models}
    assert {"Wait", "Sequence", "RetryUntilSuccessful", "Sleep"} <= ids


def test_model_output_file(tmp_path: Path) -> None:
    target = tmp_path / "palette.xml"
    done = run_aiobt("model", "--nodes", NODES, "-o", str(target))
    assert (done.returncode, done.stdout, done.stderr) == (0, "", "")
    assert target.read_text(encoding="utf-8").rstrip("\n") == _expected(False).rstrip("\n")


def test_model_needs_nodes() -> None:
    done = run_aiobt("model")
    assert done.returncode == 2
    assert done.stderr.endswith(
        "aiobt model: error: the following arguments are required: --nodes\n"
    )


def test_model_unknown_module() -> None:
    done = run_aiobt("model", "--nodes", "nope.mod:register")
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        "aiobt model: error: --nodes 'nope.mod:register': cannot import 'nope.mod': "
        "No module named 'nope'\n"
    )


def test_model_missing_nodes_file() -> None:
    done = run_aiobt("model", "--nodes", "missing.py:register")
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        "aiobt model: error: --nodes 'missing.py:register': no such file: missing.py\n"
    )


def test_model_failing_registration() -> None:
    done = run_aiobt("model", "--nodes", "robot_nodes.py:broken")
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == (
        "aiobt model: error: --nodes 'robot_nodes.py:broken' raised RegistrationError: "
        "ID [Wait] already registered\n"
    )


def test_model_unwritable_output(tmp_path: Path) -> None:
    target = tmp_path / "missing-dir" / "palette.xml"
    done = run_aiobt("model", "--nodes", NODES, "-o", str(target))
    assert done.returncode == 2
    assert done.stderr == (
        f"aiobt model: error: cannot write {target}: No such file or directory\n"
    )
