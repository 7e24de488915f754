"""Deep chains of Sequences, Fallbacks and decorators: what observers see, results,
statuses, quiet flags and errors, 300 levels down.

Inverter, ForceSuccess and ForceFailure fuse their envelope and tick into one frame
(``MappingDecorator.execute_tick``). Each differential test runs a tree twice: as built, and
with the ``execute_tick`` of every Sequence and Fallback set on the instance (a wrapper, as
the explorer and the recorder set: it must be called) and that of every Inverter,
ForceSuccess and ForceFailure set to the generic ``DecoratorNode.execute_tick``. What
observers saw (every change, SKIPPED included, in order), the results, the statuses after
each step and the errors must be the same. A walk of chains without a frame per level
(tried, see README) would have to pass these too."""

from __future__ import annotations

import functools

import pytest

import aiobt
from aiobt import NodeStatus
from aiobt.nodes.controls._sequential import SequentialNode
from aiobt.nodes.decorator_node import DecoratorNode
from aiobt.nodes.decorators._mapping import MappingDecorator
from aiobt.testing import (
    ScriptedAction,
    ScriptedCoroAction,
    TransitionRecorder,
    register_scripted,
    wrap_main,
)

from .controls._helpers import assert_matches_oracle

pytestmark = pytest.mark.anyio

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

DEPTH = 300


def _chain(
    leaf: str, depth: int = DEPTH, levels: tuple[str, ...] = ("<Sequence>{}</Sequence>",)
) -> str:
    """``depth`` nested levels over ``leaf``; level ``k`` (from the root) is
    ``levels[k % len(levels)]`` with the inner part at its ``{}``."""
    body = leaf
    for level in reversed(range(depth)):
        body = levels[level % len(levels)].format(body)
    return body


class Raises(aiobt.SyncActionNode):
    def tick(self) -> NodeStatus:
        raise RuntimeError("the arm is stuck")


class ReturnsIdle(aiobt.SyncActionNode):
    def tick(self) -> NodeStatus:
        return IDLE


class IdleTick(aiobt.SyncActionNode):
    """An execute_tick of its own that returns IDLE (the envelope would refuse it)."""

    def execute_tick(self) -> NodeStatus:
        return IDLE


def _factory(act: list[str]) -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    register_scripted(factory, "Act", ScriptedAction, returns=act or ["SUCCESS"])
    register_scripted(factory, "Wait", ScriptedCoroAction, steps=[(100.0, SUCCESS)])
    for node_type in (Raises, ReturnsIdle, IdleTick):
        factory.register_node_type(node_type.__name__, node_type)
    return factory


def _call_every_level(tree: aiobt.Tree) -> None:
    """Set each Sequence's and Fallback's execute_tick on the instance (a call per level
    whatever the tick does), and give each Inverter, ForceSuccess and ForceFailure the
    generic envelope."""
    for node in tree.iter_nodes():
        if isinstance(node, SequentialNode):
            node.execute_tick = functools.partial(type(node).execute_tick, node)  # type: ignore[method-assign]
        elif isinstance(node, MappingDecorator):
            node.execute_tick = functools.partial(DecoratorNode.execute_tick, node)  # type: ignore[method-assign]


Outcome = tuple[list[str], list[list[str]], list[str]]


async def _run(body: str, steps: list[str], act: list[str], as_built: bool) -> Outcome:
    """``(results, changes per step, statuses after each step)`` of ``steps`` (``tick`` or
    ``halt``); an error ends the run, its message as the last result. A status is its
    initial, in lower case when the node is quiet."""
    tree = _factory(act).create_tree_from_text(wrap_main(body))
    if not as_built:
        _call_every_level(tree)
    recorder = TransitionRecorder(tree, use_path=True, skipped=True)
    results: list[str] = []
    statuses: list[str] = []
    async with tree:
        for step in steps:
            try:
                if step == "tick":
                    results.append((await tree.tick_once()).name)
                else:
                    await tree.halt_tree()
                    results.append("")
            except aiobt.NodeExecutionError as exc:  # noqa: PERF203 - the run ends here
                results.append(str(exc))
                break
            finally:
                statuses.append("".join(map(_letter, tree.iter_nodes())))
    return results, recorder.steps, statuses


def _letter(node: aiobt.TreeNode) -> str:
    letter = node.status.name[0]
    return letter.lower() if node._quiet else letter


async def _same_as_generic(body: str, steps: list[str], act: list[str]) -> Outcome:
    as_built = await _run(body, steps, act, as_built=True)
    assert as_built == await _run(body, steps, act, as_built=False)
    return as_built


SEQ = "<Sequence>{}</Sequence>"
FALLBACK = "<Fallback>{}</Fallback>"
CASES = {
    # The RUNNING leaf at the bottom: resumed through each level's RUNNING child.
    "running-leaf": (_chain("<Act/>"), ["tick", "tick", "tick"], ["RUNNING", "RUNNING", "SUCCESS"]),
    # FAILURE stops each Sequence and goes on in each Fallback, whose next child fails.
    "failure": (
        _chain(
            "<Act/>",
            levels=(
                "<Sequence>{}<AlwaysSuccess/></Sequence>",
                "<Fallback>{}<AlwaysFailure/></Fallback>",
            ),
        ),
        ["tick", "tick"],
        ["RUNNING", "FAILURE"],
    ),
    # SUCCESS stops each Fallback; the Sequences go on to their next child.
    "fallbacks-stop": (
        _chain("<Act/>", levels=("<Fallback>{}<AlwaysFailure/></Fallback>", SEQ)),
        ["tick", "tick"],
        ["SUCCESS"],
    ),
    # A skipped leaf makes every level SKIPPED (each with one child), then a sibling runs.
    "skipped": (
        "<Sequence>"
        + _chain('<AlwaysSuccess _skipIf="true"/>', levels=(SEQ, FALLBACK))
        + "<Act/></Sequence>",
        ["tick", "tick"],
        ["SUCCESS"],
    ),
    # The nested level is each one's second child, resumed RUNNING.
    "running-second-child": (
        _chain("<Act/>", levels=("<Sequence><AlwaysSuccess/>{}</Sequence>",)),
        ["tick", "tick", "tick"],
        ["RUNNING", "RUNNING", "SUCCESS"],
    ),
    # A RUNNING chain halted, then started again.
    "halt": (
        _chain("<Act/>", levels=(SEQ, FALLBACK)),
        ["tick", "halt", "tick", "tick"],
        ["RUNNING"],
    ),
    # A level with conditions takes the generic envelope, whose tick() runs the loop.
    "conditions-mid-chain": (
        _chain("<Act/>", depth=150)
        .replace("<Sequence>", '<Sequence _post="n := 1">', 75)
        .replace('<Sequence _post="n := 1">', "<Sequence>", 74),
        ["tick", "tick"],
        ["RUNNING", "SUCCESS"],
    ),
    # A leaf waiting on its task is quiet, and so is every level above it; with the root's
    # conditions, the generic envelope sets the root's flag.
    "quiet": (_chain("<Wait/>"), ["tick", "tick"], []),
    "quiet-below-conditions": (
        _chain("<Wait/>").replace("<Sequence>", '<Sequence _post="n := 1">', 1),
        ["tick", "tick"],
        [],
    ),
    "failure-below-conditions": (
        _chain("<Act/>").replace("<Sequence>", '<Sequence _post="n := 1">', 1),
        ["tick"],
        ["FAILURE"],
    ),
    # Decorators between the levels, with every outcome of their child.
    "decorators-running": (
        _chain(
            "<Act/>",
            levels=(SEQ, "<Inverter>{}</Inverter>", "<ForceSuccess>{}</ForceSuccess>", FALLBACK),
        ),
        ["tick", "tick", "tick", "halt", "tick"],
        ["RUNNING", "SUCCESS", "FAILURE", "RUNNING"],
    ),
    "decorators-mixed": (
        _chain(
            "<Act/>",
            levels=(
                "<ForceFailure>{}</ForceFailure>",
                "<Fallback>{}<AlwaysFailure/></Fallback>",
                "<Inverter>{}</Inverter>",
                "<Sequence><AlwaysSuccess/>{}</Sequence>",
            ),
        ),
        ["tick", "tick", "tick"],
        ["SUCCESS", "FAILURE", "RUNNING"],
    ),
    "decorators-skipped": (
        "<Sequence>"
        + _chain('<Act _skipIf="true"/>', levels=("<Inverter>{}</Inverter>", SEQ))
        + "<ForceFailure><Act/></ForceFailure></Sequence>",
        ["tick"],
        ["SUCCESS"],
    ),
    "decorators-quiet": (
        _chain("<Wait/>", levels=("<Inverter>{}</Inverter>", "<ForceSuccess>{}</ForceSuccess>")),
        ["tick", "tick"],
        [],
    ),
    "decorators-conditions": (
        _chain("<Act/>", depth=40, levels=('<Inverter _post="n := 1">{}</Inverter>', SEQ)),
        ["tick", "tick"],
        ["RUNNING", "FAILURE"],
    ),
    "inverter-child-returns-idle": (
        "<Sequence><Inverter><ReturnsIdle/></Inverter></Sequence>",
        ["tick"],
        [],
    ),
    "force-success-child-returns-idle": (
        "<Sequence><ForceSuccess><ReturnsIdle/></ForceSuccess></Sequence>",
        ["tick"],
        [],
    ),
    "inverter-child-gives-idle": (
        "<Sequence><Inverter><IdleTick/></Inverter></Sequence>",
        ["tick"],
        [],
    ),
    "force-success-child-gives-idle": (
        "<Sequence><ForceSuccess><IdleTick/></ForceSuccess></Sequence>",
        ["tick"],
        [],
    ),
    "sequence-child-gives-idle": (_chain("<IdleTick/>", depth=5), ["tick"], []),
    "force-failure-child-raises": ("<ForceFailure><Raises/></ForceFailure>", ["tick"], []),
    # The leaf returns IDLE: the error is its parent's, 300 levels down.
    "idle-at-depth": (_chain("<ReturnsIdle/>"), ["tick"], []),
    # The leaf raises: the error is the leaf's.
    "raises-at-depth": (
        _chain("<Raises/>", levels=(SEQ, FALLBACK)),
        ["tick"],
        [],
    ),
}


@pytest.mark.parametrize(
    ("body", "steps", "act"), [pytest.param(*case, id=name) for name, case in CASES.items()]
)
async def test_deep_chain_does_what_the_generic_envelope_does(
    body: str, steps: list[str], act: list[str]
) -> None:
    await _same_as_generic(body, steps, act)


async def test_running_chain_records_every_level_in_order() -> None:
    results, changes, statuses = await _same_as_generic(
        _chain("<Act/>", depth=3), ["tick", "tick"], ["RUNNING", "SUCCESS"]
    )
    assert results == ["RUNNING", "SUCCESS"]
    assert changes == [
        [
            "Sequence::1 IDLE->RUNNING",
            "Sequence::2 IDLE->RUNNING",
            "Sequence::3 IDLE->RUNNING",
            "Act::4 IDLE->RUNNING",
        ],
        [
            "Act::4 RUNNING->SUCCESS",
            "Act::4 SUCCESS->IDLE",
            "Sequence::3 RUNNING->SUCCESS",
            "Sequence::3 SUCCESS->IDLE",
            "Sequence::2 RUNNING->SUCCESS",
            "Sequence::2 SUCCESS->IDLE",
            "Sequence::1 RUNNING->SUCCESS",
            "Sequence::1 SUCCESS->IDLE",
        ],
    ]
    assert statuses == ["RRRR", "IIII"]


async def test_failure_at_depth_resets_every_level() -> None:
    results, changes, statuses = await _same_as_generic(_chain("<Act/>"), ["tick"], ["FAILURE"])
    assert results == ["FAILURE"]
    assert statuses == ["I" * (DEPTH + 1)]
    # Each level: RUNNING on the way down; on the way up its child reset, then its FAILURE.
    assert changes[0][DEPTH : DEPTH + 4] == [
        f"Act::{DEPTH + 1} IDLE->FAILURE",
        f"Act::{DEPTH + 1} FAILURE->IDLE",
        f"Sequence::{DEPTH} RUNNING->FAILURE",
        f"Sequence::{DEPTH} FAILURE->IDLE",
    ]
    assert changes[0][-2:] == ["Sequence::1 RUNNING->FAILURE", "Sequence::1 FAILURE->IDLE"]


async def test_halted_chain_halts_every_level() -> None:
    results, changes, statuses = await _same_as_generic(
        _chain("<Act/>"), ["tick", "halt"], ["RUNNING"]
    )
    assert results == ["RUNNING", ""]
    assert statuses == ["R" * (DEPTH + 1), "I" * (DEPTH + 1)]
    assert sorted(changes[1]) == sorted(
        [f"Sequence::{uid} RUNNING->IDLE" for uid in range(1, DEPTH + 1)]
        + [f"Act::{DEPTH + 1} RUNNING->IDLE"]
    )


async def test_a_skipped_chain_is_skipped_at_every_level() -> None:
    results, changes, _ = await _same_as_generic(*CASES["skipped"])
    assert results == ["SUCCESS", "SUCCESS"]
    skipped = [line for line in changes[0] if "SKIPPED" in line]
    assert skipped[:4] == [
        f"AlwaysSuccess::{DEPTH + 2} IDLE->SKIPPED",
        f"AlwaysSuccess::{DEPTH + 2} SKIPPED->IDLE",
        f"{'Sequence' if DEPTH % 2 else 'Fallback'}::{DEPTH + 1} IDLE->SKIPPED",
        f"{'Sequence' if DEPTH % 2 else 'Fallback'}::{DEPTH + 1} SKIPPED->IDLE",
    ]
    assert len(skipped) == 2 * (DEPTH + 1)


async def test_a_chain_waiting_on_a_task_is_quiet() -> None:
    _, _, statuses = await _same_as_generic(CASES["quiet"][0], ["tick"], [])
    assert statuses == ["r" * (DEPTH + 1)]


async def test_errors_at_depth_are_located_at_their_node() -> None:
    results, _, _ = await _same_as_generic(CASES["idle-at-depth"][0], ["tick"], [])
    assert results == [
        f"Exception in node 'Sequence::{DEPTH}' [Sequence]: Node [ReturnsIdle]: you are not "
        "allowed to set manually the status to IDLE. If you know what you are doing (?) use "
        "reset_status() instead."
    ]
    results, _, _ = await _same_as_generic(CASES["raises-at-depth"][0], ["tick"], [])
    assert results == [f"Exception in node 'Raises::{DEPTH + 1}' [Raises]: the arm is stuck"]


async def test_a_level_with_execute_tick_set_on_the_instance_is_called() -> None:
    """The explorer and the recorder wrap a node's execute_tick on the instance: nothing
    (a fused parent, a walk) may pass that wrapper by."""
    tree = _factory(["RUNNING", "SUCCESS"]).create_tree_from_text(wrap_main(_chain("<Act/>")))
    middle = next(node for node in tree.iter_nodes() if node.full_path == "Sequence::150")
    original = middle.execute_tick
    calls: list[NodeStatus] = []

    def counting() -> NodeStatus:
        calls.append(original())
        return calls[-1]

    middle.execute_tick = counting  # type: ignore[method-assign]
    async with tree:
        assert await tree.tick_once() is RUNNING
        assert await tree.tick_once() is SUCCESS
    assert calls == [RUNNING, SUCCESS]


async def test_a_tick_callback_set_mid_chain_is_called() -> None:
    factory = _factory(["RUNNING"])
    acts = register_scripted(factory, "Act2", ScriptedAction, returns=["RUNNING"])
    tree = factory.create_tree_from_text(wrap_main(_chain("<Act2/>")))
    nodes = {node.full_path: node for node in tree.iter_nodes()}
    (act,) = acts.instances
    seen: list[str] = []

    def pre_tick(node: aiobt.TreeNode) -> NodeStatus | None:
        seen.append(node.full_path)
        return FAILURE if len(seen) == 1 else None

    nodes["Sequence::200"].set_pre_tick_function(pre_tick)
    async with tree:
        assert await tree.tick_once() is FAILURE  # the callback's FAILURE replaced its tick
        assert act.counters.starts == 0
        assert await tree.tick_once() is RUNNING
        assert act.counters.starts == 1
    assert seen == ["Sequence::200", "Sequence::200"]


@pytest.mark.oracle
@pytest.mark.parametrize(
    ("levels", "returns"),
    [
        pytest.param((SEQ,), "R R S", id="sequences"),
        pytest.param((SEQ, FALLBACK), "R F", id="mixed-failure"),
        pytest.param(("<Fallback>{}<Sync name='b'/></Fallback>", SEQ), "R F R S", id="siblings"),
    ],
)
async def test_deep_chain_matches_oracle(levels: tuple[str, ...], returns: str) -> None:
    body = _chain('<Act name="a"/>', levels=levels)
    await assert_matches_oracle(body, {"a": returns, "b": "F"}, ["tick"] * 5)


async def test_decorator_errors_are_located_at_their_node() -> None:
    results, _, _ = await _same_as_generic(*CASES["inverter-child-gives-idle"])
    assert results == [
        "Exception in node 'Inverter::2' [Inverter]: [Inverter]: A children should not return IDLE"
    ]
    results, _, _ = await _same_as_generic(*CASES["force-success-child-gives-idle"])
    assert results == [
        "Exception in node 'Sequence::1' [Sequence]: Node [ForceSuccess]: you are not allowed "
        "to set manually the status to IDLE. If you know what you are doing (?) use "
        "reset_status() instead."
    ]
