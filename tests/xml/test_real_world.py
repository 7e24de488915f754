"""Real-world trees (``tests/data/real_world/``), run on aiobt and on BehaviorTree.CPP 4.8.2
(behaviortreepy): a tree in the style of BT.CPP's scripting tutorials (bare ``&&`` in
attribute values), a Nav2-style navigation tree, and MoveIt Pro style objectives (tree IDs
that are display names, with spaces, one file per objective).

The custom leaves are scripted on both engines, by the helpers of the control-node oracle
tests (``tests/nodes/controls/_helpers.py``): a stateful action (``on_start`` /
``on_running``, logged) or a condition, returning the next letter of its instance's script
(R, S, F; the last repeats). The behaviortreepy bindings cannot declare ports on
Python nodes, so the leaves have none: data flows through scripts, pre/post conditions and
SubTree remapping. Each tick's status, the order of the leaf calls and the final root
blackboard are compared (numbers by value: 4.8.2 stores ``true`` and comparisons as ints).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.xml import read_file
from tests.nodes.controls._helpers import Script, leaf_classes, oracle_callbacks

pytestmark = pytest.mark.anyio

DATA = Path(__file__).resolve().parents[1] / "data" / "real_world"

#: What a run gave: the status of each tick ("error" ends it), the leaf calls, the blackboard.
Run = tuple[list[str], list[str], dict[str, object]]


@dataclass(frozen=True)
class RealTree:
    id: str
    files: tuple[str, ...]
    main: str
    actions: tuple[str, ...]
    conditions: tuple[str, ...] = ()
    returns: Mapping[str, str] = field(default_factory=dict)
    initial: Mapping[str, int] = field(default_factory=dict)
    ticks: int = 20


TUTORIAL_IDS = ("SaySomething", "OpenDoor", "PickLock", "PassThroughDoor")
NAV2_ACTIONS = (
    "ComputePathToPose",
    "FollowPath",
    "ClearGlobalCostmap",
    "ClearLocalCostmap",
    "Spin",
    "Wait",
    "BackUp",
)
NAV2_CONDITIONS = ("IsPathValid", "GoalUpdated")
NAV2_START = {"plans": 0, "error_code": 0, "recoveries": 0}
MOVEIT_FILES = (
    "moveit_pro/open_gripper.xml",
    "moveit_pro/close_gripper.xml",
    "moveit_pro/look_at_table.xml",
    "moveit_pro/pick_object.xml",
)
MOVEIT_ACTIONS = (
    "MoveGripper",
    "MoveToWaypoint",
    "TakeSnapshot",
    "DetectObject",
    "PlanGrasp",
    "ExecuteTrajectory",
)

TREES = [
    RealTree(
        "tutorial-door-opens",
        ("btcpp_tutorial_scripting.xml",),
        "MainTree",
        TUTORIAL_IDS,
        returns={"open": "R S", "pass": "R R S"},
        initial={"attempts": 0, "door_open": 0},
    ),
    RealTree(
        "tutorial-lock-picked",
        ("btcpp_tutorial_scripting.xml",),
        "MainTree",
        TUTORIAL_IDS,
        returns={"open": "F", "pick": "R F R F S", "pass": "S"},
        initial={"attempts": 0, "door_open": 0},
    ),
    RealTree(
        "tutorial-success-if",
        ("btcpp_tutorial_scripting.xml",),
        "MainTree",
        TUTORIAL_IDS,
        returns={"open": "F", "pick": "F F F", "pass": "F"},
        initial={"attempts": 3, "door_open": 1},
    ),
    RealTree(
        "nav2-straight",
        ("nav2_style.xml",),
        "NavigateToPose",
        NAV2_ACTIONS,
        NAV2_CONDITIONS,
        returns={"path_valid": "F S", "goal_updated": "F", "planner": "R S", "controller": "R R S"},
        initial=NAV2_START,
    ),
    RealTree(
        "nav2-replans-and-recovers",
        ("nav2_style.xml",),
        "NavigateToPose",
        NAV2_ACTIONS,
        NAV2_CONDITIONS,
        returns={
            "path_valid": "F S S F S",
            "goal_updated": "F F S F",
            "planner": "F R S S",
            "clear_global": "S",
            "controller": "R F R R S",
            "clear_local": "R S",
            "spin": "S",
            "wait": "S",
            "backup": "S",
        },
        initial=NAV2_START,
        ticks=30,
    ),
    RealTree(
        "nav2-gives-up",
        ("nav2_style.xml",),
        "NavigateToPose",
        NAV2_ACTIONS,
        NAV2_CONDITIONS,
        returns={
            "path_valid": "F",
            "goal_updated": "F",
            "planner": "F",
            "clear_global": "R S",
            "wait": "R S",
            "backup": "F",
        },
        initial=NAV2_START,
        ticks=40,
    ),
    RealTree(
        "moveit-pick",
        MOVEIT_FILES,
        "Pick Object",
        MOVEIT_ACTIONS,
        returns={"detect": "F S", "plan": "R S", "approach": "R R S"},
        initial={"views": 0, "grasps": 0},
    ),
    RealTree(
        "moveit-no-grasp",
        MOVEIT_FILES,
        "Pick Object",
        MOVEIT_ACTIONS,
        returns={"detect": "S", "plan": "F"},
        initial={"views": 0, "grasps": 0},
    ),
]


def _number(value: object) -> object:
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, (int, float)):
        return float(value)
    return value


def _same_blackboard(a: Mapping[str, object], b: Mapping[str, object]) -> bool:
    if a.keys() != b.keys():
        return False
    for key, value in a.items():
        x, y = _number(value), _number(b[key])
        if isinstance(x, float) and isinstance(y, float):
            if not math.isclose(x, y, rel_tol=1e-9):
                return False
        elif x != y:
            return False
    return True


async def run_aiobt(case: RealTree) -> Run:
    script = Script(case.returns)
    Act, Cond, _ = leaf_classes(script)
    factory = aiobt.BehaviorTreeFactory()
    for node_id in case.actions:
        factory.register_node_type(node_id, Act)
    for node_id in case.conditions:
        factory.register_node_type(node_id, Cond)
    with warnings.catch_warnings():
        # MoveIt Pro IDs warn (test_moveit_ids_warn_with_file_and_line checks them)
        warnings.simplefilter("ignore", aiobt.LoadWarning)
        for name in case.files:
            factory.register_behavior_tree_from_file(DATA / name)
    bb = aiobt.Blackboard.create()
    for key, value in case.initial.items():
        bb.set(key, value)
    tree = factory.create_tree(case.main, bb)
    statuses: list[str] = []
    async with tree:
        for _ in range(case.ticks):
            try:
                status = await tree.tick_exactly_once()
            except aiobt.NodeExecutionError:
                statuses.append("error")
                break
            statuses.append(status.name)
            if status is not NodeStatus.RUNNING:
                break
    snapshot: dict[str, object] = {}
    for key in bb.get_keys():
        entry = bb.get_entry(key)
        assert entry is not None
        snapshot[key] = entry.value
    return statuses, script.log, snapshot


def _oracle_value(bb: Any, key: str) -> object:
    text = bb.get_string(key)
    try:
        return float(text)
    except ValueError:
        return text


def run_oracle(bt: Any, case: RealTree) -> Run:
    script = Script(case.returns)
    on_start, on_running, on_halted, tick = oracle_callbacks(bt, script)
    factory = bt.BehaviorTreeFactory()
    for node_id in case.actions:
        factory.register_simple_stateful_action(node_id, on_start, on_running, on_halted)
    for node_id in case.conditions:
        factory.register_simple_condition(node_id, tick)
    for name in case.files:
        # The bindings' *_from_file cannot convert a path (no std::filesystem caster).
        factory.register_behavior_tree_from_text((DATA / name).read_text())
    bb = bt.Blackboard.create()
    for key, value in case.initial.items():
        bb.set_int(key, value)
    tree = factory.create_tree(case.main, bb)
    statuses: list[str] = []
    for _ in range(case.ticks):
        try:
            status = str(tree.tick_exactly_once()).rsplit(".", 1)[-1]
        except Exception:
            statuses.append("error")
            break
        statuses.append(status)
        if status != "RUNNING":
            break
    snapshot = {key: _oracle_value(bb, key) for key in bb.get_keys()}
    return statuses, script.log, snapshot


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


@pytest.mark.oracle
@pytest.mark.parametrize("case", TREES, ids=[t.id for t in TREES])
async def test_real_world_tree_matches_btcpp(bt: Any, case: RealTree) -> None:
    mine = await run_aiobt(case)
    theirs = run_oracle(bt, case)
    assert mine[0] == theirs[0], "statuses"
    assert mine[1] == theirs[1], "leaf calls"
    assert _same_blackboard(mine[2], theirs[2]), f"aiobt {mine[2]} != BT.CPP {theirs[2]}"
    assert mine[0][-1] in ("SUCCESS", "FAILURE"), "the run ends"


# --------------------------------------------------------------------------------------------
# What the reader accepts for them, with exact locations


def test_moveit_ids_warn_with_file_and_line() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("MoveGripper", lambda node: True)
    path = DATA / "moveit_pro" / "open_gripper.xml"
    with pytest.warns(aiobt.LoadWarning) as caught:
        factory.register_behavior_tree_from_file(path)
    (record,) = caught
    assert str(record.message) == (
        f"File \"{path}\", line 3: the tree ID 'Open Gripper' contains spaces: aiobt loads it "
        "as BehaviorTree.CPP 4.8 does (MoveIt Pro names its objectives so), but "
        "BehaviorTree.CPP 4.9 and later refuse it"
    )
    assert record.filename == __file__
    assert factory.registered_behavior_trees() == ["Open Gripper"]


def test_tutorial_scripts_keep_their_ampersands() -> None:
    document = read_file(DATA / "btcpp_tutorial_scripting.xml")
    tree = document.tree("MainTree")
    assert tree is not None
    codes = [node.get("code") for node in tree.root.iter_nodes() if node.get("code")]
    assert codes == [
        " msg := 'hello world'; A := 42; B := 3.5 ",
        " ready := A > B && msg != '' ",
        "A == 42 && B < 4",
    ]
    passing = [node for node in tree.root.iter_nodes() if node.name == "pass"]
    assert passing[0].get("_successIf") == "door_open && attempts > 5"
    assert passing[0].line == 23
