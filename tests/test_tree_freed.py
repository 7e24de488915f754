"""A tree nobody references any more is freed by reference counting alone.

Its objects form no reference cycle, so dropping the last reference frees them at once,
without waiting for Python's cyclic garbage collector (which would otherwise have to find
every node of every dropped tree). Each test runs with the collector disabled, watches the
tree's objects through weak references, drops the tree and checks that they died; then a
collection (keeping what it finds, ``DEBUG_SAVEALL``) must find none of aiobt's objects.

Trees: the 49-node mission of ``benchmarks/bench_create.py``, and one of every built-in
node type (with SubTrees, remapping, ``_autoremap``, pre- and post-conditions, a coroutine
action and timers); created (the first tree of a definition is built, the next ones are
copied from its plan's templates), ticked to completion, halted while a coroutine action
and timers are pending, on asyncio and trio.
"""

from __future__ import annotations

import ast
import gc
import sys
import weakref
from collections.abc import Awaitable, Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import anyio
import anyio.lowlevel
import pytest
from greenlet import greenlet

import aiobt
from aiobt import NodeStatus, TreeNode
from aiobt.nodes.actions.always_success_node import AlwaysSuccessNode
from aiobt.nodes.control_node import ControlNode
from aiobt.nodes.controls.sequence_node import SequenceNode
from aiobt.nodes.decorator_node import DecoratorNode
from aiobt.nodes.decorators.inverter_node import InverterNode
from aiobt.nodes.tree_node import NodeConfig

SUCCESS = NodeStatus.SUCCESS
RUNNING = NodeStatus.RUNNING


def benchmark_mission() -> str:
    """The 49-node tree of ``benchmarks/bench_create.py`` (its row create_tree/49), read
    from the benchmark's source."""
    source = (Path(__file__).parents[1] / "benchmarks" / "bench_create.py").read_text()
    for statement in ast.parse(source).body:
        if isinstance(statement, ast.Assign) and any(
            isinstance(target, ast.Name) and target.id == "MISSION" for target in statement.targets
        ):
            text: str = ast.literal_eval(statement.value)
            return text
    raise AssertionError("benchmarks/bench_create.py has no MISSION")


MISSION = benchmark_mission()

#: Every built-in node type. ``{wait_ms}`` is how long the timers (Sleep, Delay) wait and
#: ``Work`` (a coroutine action) sleeps: short to run it to completion, long to halt it
#: while they are pending (Timeout's deadline is longer still).
EVERY_NODE = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence _onHalted="halted := 'yes'">
      <Script code="n := 2; flag := true; txt := 'a'; real := 1.5"/>
      <Script code="{code}"/>
      <SetBlackboard output_key="copy" value="{n}"/>
      <UnsetBlackboard key="nothing"/>
      <AsyncSequence><AlwaysSuccess/></AsyncSequence>
      <SequenceWithMemory><AlwaysSuccess/><AlwaysSuccess/></SequenceWithMemory>
      <ReactiveSequence><ScriptCondition code="flag"/><AlwaysSuccess/></ReactiveSequence>
      <Fallback><AlwaysFailure/><AlwaysSuccess/></Fallback>
      <AsyncFallback><AlwaysFailure/><AlwaysSuccess/></AsyncFallback>
      <ReactiveFallback><ScriptCondition code="!flag"/><AlwaysSuccess/></ReactiveFallback>
      <IfThenElse><ScriptCondition code="flag"/><AlwaysSuccess/><AlwaysFailure/></IfThenElse>
      <WhileDoElse><ScriptCondition code="!flag"/><AlwaysFailure/><AlwaysSuccess/></WhileDoElse>
      <TryCatch><AlwaysSuccess/><AlwaysSuccess/></TryCatch>
      <Switch2 variable="{txt}" case_1="a" case_2="b">
        <AlwaysSuccess/><AlwaysFailure/><AlwaysFailure/></Switch2>
      <Switch3 variable="{txt}" case_1="b" case_2="c" case_3="a">
        <AlwaysFailure/><AlwaysFailure/><AlwaysSuccess/><AlwaysFailure/></Switch3>
      <Switch4 variable="{txt}" case_1="x" case_2="y" case_3="z" case_4="w">
        <AlwaysFailure/><AlwaysFailure/><AlwaysFailure/><AlwaysFailure/><AlwaysSuccess/>
      </Switch4>
      <Switch5 variable="{txt}" case_1="a" case_2="b" case_3="c" case_4="d" case_5="e">
        <AlwaysSuccess/><AlwaysFailure/><AlwaysFailure/><AlwaysFailure/><AlwaysFailure/>
        <AlwaysFailure/></Switch5>
      <Switch6 variable="{txt}" case_1="a" case_2="b" case_3="c" case_4="d" case_5="e"
               case_6="f">
        <AlwaysSuccess/><AlwaysFailure/><AlwaysFailure/><AlwaysFailure/><AlwaysFailure/>
        <AlwaysFailure/><AlwaysFailure/></Switch6>
      <Inverter><AlwaysFailure/></Inverter>
      <ForceSuccess><AlwaysFailure/></ForceSuccess>
      <Inverter><ForceFailure><AlwaysSuccess/></ForceFailure></Inverter>
      <Repeat num_cycles="2"><AlwaysSuccess/></Repeat>
      <RetryUntilSuccessful num_attempts="2"><AlwaysSuccess/></RetryUntilSuccessful>
      <Inverter><KeepRunningUntilFailure><AlwaysFailure/></KeepRunningUntilFailure></Inverter>
      <RunOnce><AlwaysSuccess/></RunOnce>
      <Precondition if="flag" else="FAILURE"><AlwaysSuccess/></Precondition>
      <LoopInt queue="1;2" value="{i}"><AlwaysSuccess/></LoopInt>
      <LoopBool queue="true;false" value="{b}"><AlwaysSuccess/></LoopBool>
      <LoopDouble queue="0.5" value="{d}"><AlwaysSuccess/></LoopDouble>
      <LoopString queue="x;y" value="{s}"><AlwaysSuccess/></LoopString>
      <SkipUnlessUpdated entry="n"><AlwaysSuccess/></SkipUnlessUpdated>
      <WaitValueUpdate entry="n"><AlwaysSuccess/></WaitValueUpdate>
      <ForceSuccess><WasEntryUpdated entry="n"/></ForceSuccess>
      <SubTree ID="Remapped" value="{n}" result="{copy}" label="fixed"/>
      <SubTree ID="Auto" _autoremap="true"/>
      <AlwaysSuccess _skipIf="!flag" _onSuccess="ok := true" _post="posted := true"/>
      <AlwaysSuccess _successIf="flag" _failureIf="!flag" _onFailure="bad := true"/>
      <Parallel success_count="-1" failure_count="1">
        <Sleep msec="{wait_ms}"/>
        <Delay delay_msec="{wait_ms}"><AlwaysSuccess/></Delay>
        <Timeout msec="100000"><Work _while="flag" _onHalted="work_halted := 'yes'"/></Timeout>
      </Parallel>
      <ParallelAll max_failures="1"><Work/><AlwaysSuccess/></ParallelAll>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Remapped">
    <Sequence>
      <Script code="result := value + 1; seen := label"/>
      <SubTree ID="Auto" n="{value}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Auto">
    <Sequence><Script code="auto := n"/><ScriptCondition code="auto &gt; 0"/></Sequence>
  </BehaviorTree>
</root>"""


def mission_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", lambda node: SUCCESS)
    factory.register_simple_condition("Check", lambda node: SUCCESS)
    factory.register_behavior_tree_from_text(MISSION)
    return factory


def every_node_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()

    async def work(node: Any) -> bool:
        await anyio.sleep(node.config.blackboard.get("wait_ms") / 1000)
        return True

    factory.register_simple_action("Work", work)
    factory.register_behavior_tree_from_text(EVERY_NODE)
    return factory


def filled(**values: object) -> aiobt.Blackboard:
    blackboard = aiobt.Blackboard.create()
    for key, value in values.items():
        blackboard.set(key, value)
    return blackboard


def mission_tree(factory: aiobt.BehaviorTreeFactory) -> aiobt.Tree:
    return factory.create_tree("Mission", filled(pick="shelf", drop="dock", item="box"))


def every_node_tree(factory: aiobt.BehaviorTreeFactory, wait_ms: int) -> aiobt.Tree:
    return factory.create_tree("Main", filled(wait_ms=wait_ms, code="dynamic := n"))


def watch(tree: aiobt.Tree) -> list[weakref.ref[Any]]:
    """Weak references to the tree, its context, its runner, nodes and blackboards."""
    context = tree._context
    objects: list[object] = [tree, context, context.runner, *tree.iter_nodes()]
    objects.extend(info.blackboard for info in tree.subtrees)
    return [weakref.ref(item) for item in objects]


def alive(refs: list[weakref.ref[Any]]) -> list[str]:
    return [repr(ref()) for ref in refs if ref() is not None]


def ours(item: object) -> bool:
    """An object of aiobt's (or a tree runner's greenlet)."""
    return type(item).__module__.startswith("aiobt") or isinstance(item, greenlet)


@contextmanager
def no_collector() -> Iterator[None]:
    """The cyclic collector off (and what it left behind before, collected first)."""
    gc.collect()
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def collected_of_ours() -> list[str]:
    """What a collection finds of aiobt's objects: nothing, if they formed no cycle."""
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        gc.collect()
        found = sorted({type(item).__qualname__ for item in gc.garbage if ours(item)})
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
    return found


def assert_freed(refs: list[weakref.ref[Any]]) -> None:
    assert alive(refs) == []
    assert collected_of_ours() == []


def check_created(make: Callable[[], aiobt.Tree]) -> None:
    with no_collector():
        # The first tree of a definition is built; the next ones are copied from its plan.
        for _ in range(3):
            refs = watch(make())
            assert_freed(refs)


def test_mission_tree_is_freed_when_dropped() -> None:
    factory = mission_factory()
    check_created(lambda: factory.create_tree("Mission"))


def test_tree_of_every_node_type_is_freed_when_dropped() -> None:
    factory = every_node_factory()
    check_created(lambda: every_node_tree(factory, 1))


def test_tree_from_text_is_freed_when_dropped() -> None:
    factory = mission_factory()
    check_created(lambda: factory.create_tree_from_text(MISSION))


#: From Python 3.12 on, a cancellation that anyio or trio raise and catch in their own code
#: (a task group's exit, the deadline inside ``trio.sleep``) stays in a reference cycle with
#: the frames of its traceback, and those frames' callers (``f_back``) reach the action's
#: frames and the tree's; on asyncio the loop also holds that cancellation until its next
#: step. A tree that ran actions is then freed by the collector after that step, not by
#: reference counting alone. Before 3.12 nothing of it is in a cycle.
CAUGHT_CANCELLATIONS_HOLD_FRAMES = sys.version_info >= (3, 12)


async def check_ran(
    make: Callable[[], aiobt.Tree], run: Callable[[aiobt.Tree], Awaitable[None]]
) -> None:
    with no_collector():
        for _ in range(2):  # the plan's first tree, and one copied from its templates
            tree = make()
            await run(tree)
            refs = watch(tree)
            del tree
            if CAUGHT_CANCELLATIONS_HOLD_FRAMES:
                # No leak: after a few loop steps, what those cycles hold is collected.
                for _ in range(3):
                    await anyio.lowlevel.checkpoint()
                gc.collect()
                assert alive(refs) == []
            else:
                assert_freed(refs)


async def test_mission_tree_is_freed_after_running() -> None:
    factory = mission_factory()

    async def run(tree: aiobt.Tree) -> None:
        assert await tree.tick_while_running() is SUCCESS

    await check_ran(lambda: mission_tree(factory), run)


async def test_tree_of_every_node_type_is_freed_after_running() -> None:
    factory = every_node_factory()

    async def run(tree: aiobt.Tree) -> None:
        assert await tree.tick_while_running(sleep=0.001) is SUCCESS
        assert tree.root_blackboard().get("copy") == 3  # the remapped "result"

    await check_ran(lambda: every_node_tree(factory, 1), run)


@pytest.mark.parametrize("halt", [True, False], ids=["halt_tree", "scope_exit"])
async def test_tree_is_freed_after_a_halt_with_tasks_and_timers_pending(halt: bool) -> None:
    """Halted by ``halt_tree()``, or by the scope's exit, while ``Work`` (a coroutine
    action), Sleep, Delay and Timeout wait."""
    factory = every_node_factory()

    async def run(tree: aiobt.Tree) -> None:
        async with tree:
            await run_to_the_timers(tree)
            if halt:
                await tree.halt_tree()
        assert tree.root_blackboard().get("work_halted") == "yes"
        assert tree.root_blackboard().get("halted") == "yes"

    await check_ran(lambda: every_node_tree(factory, 100_000), run)


async def run_to_the_timers(tree: aiobt.Tree) -> None:
    """Tick until the tree waits on its timers and on ``Work``, in the last Parallel (the
    Loop nodes before it take a tick per value)."""
    for _ in range(20):
        assert await tree.tick_once() is RUNNING
        if len(tree._context.timers) == 3:  # Sleep's, Delay's and Timeout's
            return
    raise AssertionError("the tree never reached its timers")


def tick_until_done(node: TreeNode) -> NodeStatus:
    for _ in range(20):
        status = node.execute_tick()
        if status is not RUNNING:
            return status
    raise AssertionError(f"{node} still RUNNING")


def test_a_kept_root_keeps_its_tree_whole() -> None:
    factory = mission_factory()
    with no_collector():
        mission_tree(factory)
        tree = mission_tree(factory)
        refs = watch(tree)
        root = tree.root_node
        blackboard = tree.root_blackboard()
        del tree
        assert len(alive(refs)) == len(refs) - 1  # all but the Tree itself
        assert tick_until_done(root) is SUCCESS
        assert blackboard.get("state") == "done"
        assert [child._parent_node() for child in root.iter_children()] == [root] * 9
        del root, blackboard
        assert_freed(refs)


def test_a_kept_leaf_outlives_its_parents() -> None:
    """A node references its parent weakly: a leaf kept alone stays usable, as a root."""
    factory = mission_factory()
    with no_collector():
        tree = mission_tree(factory)
        leaf = next(node for node in tree.iter_nodes() if node.name == "Script")
        assert leaf._parent_node() is tree.root_node
        refs = watch(tree)
        del tree
        assert leaf._parent_node() is None
        assert tick_until_done(leaf) is SUCCESS
        assert leaf.config.blackboard.get("state") == "start"
        leaf._quiet = True
        leaf._wake()  # no parent to tell
        assert not leaf._quiet
        assert len(alive(refs)) == 4  # the leaf, its context, runner and blackboard
        del leaf
        assert_freed(refs)


@pytest.mark.parametrize("attach", ["add_child", "set_child"])
def test_nodes_attached_by_hand_are_freed(attach: str) -> None:
    """A tree assembled by hand, with ``add_child``/``set_child``, forms no cycle either."""
    config = NodeConfig(aiobt.Blackboard.create())
    with no_collector():
        leaf = AlwaysSuccessNode("leaf", config)
        parent: ControlNode | DecoratorNode
        if attach == "add_child":
            parent = SequenceNode("parent", config)
            parent.add_child(leaf)
        else:
            parent = InverterNode("parent", config)
            parent.set_child(leaf)
        assert leaf._parent_node() is parent
        refs: list[weakref.ref[Any]] = [weakref.ref(parent), weakref.ref(leaf)]
        del parent, leaf
        assert_freed(refs)
