"""The Tree: tick modes, wake-ups, halting, observers, accessors."""

from __future__ import annotations

import io
from typing import Any

import anyio
import pytest

import aiobt
from aiobt import NodeStatus

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


def wrap(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


class Recorder(aiobt.StatusChangeLogger):
    def __init__(self, tree: aiobt.Tree) -> None:
        super().__init__(tree)
        self.lines: list[str] = []

    def callback(
        self, timestamp: float, node: aiobt.TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        self.lines.append(f"{node.name} {prev_status.name}->{status.name}")

    def take(self) -> list[str]:
        lines, self.lines = self.lines, []
        return lines


class Twice(aiobt.StatefulActionNode):
    """RUNNING once, then SUCCESS; counts halts."""

    halts = 0

    def on_start(self) -> NodeStatus:
        return RUNNING

    def on_running(self) -> NodeStatus:
        return SUCCESS

    def on_halted(self) -> None:
        type(self).halts += 1


def make(body: str, **types: type[aiobt.TreeNode]) -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()
    for name, cls in types.items():
        factory.register_node_type(name, cls)
    return factory.create_tree_from_text(wrap(body))


async def test_tick_once_reticks_while_a_node_asks_for_it() -> None:
    tree = make("<AsyncSequence><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/></AsyncSequence>")
    async with tree:
        assert await tree.tick_once() is SUCCESS


async def test_tick_exactly_once_never_reticks() -> None:
    tree = make("<AsyncSequence><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/></AsyncSequence>")
    async with tree:
        statuses = [await tree.tick_exactly_once() for _ in range(3)]
    assert statuses == [RUNNING, RUNNING, SUCCESS]


async def test_only_the_root_is_reset_after_completion() -> None:
    tree = make("<Sequence><AlwaysSuccess/></Sequence>")
    recorder = Recorder(tree)
    async with tree:
        assert await tree.tick_once() is SUCCESS
    assert recorder.take() == [
        "Sequence IDLE->RUNNING",
        "AlwaysSuccess IDLE->SUCCESS",
        "AlwaysSuccess SUCCESS->IDLE",
        "Sequence RUNNING->SUCCESS",
        "Sequence SUCCESS->IDLE",
    ]
    assert tree.root_node.status is IDLE


async def test_root_skipped_ends_every_mode() -> None:
    tree = make('<AlwaysSuccess _skipIf="true"/>')
    assert await tree.tick_while_running() is SKIPPED


async def test_control_returning_skipped_ends_idle() -> None:
    """Differs from BT.CPP: the Sequence is IDLE again, so its own _successIf is checked."""
    tree = make('<Sequence _successIf="s"><AlwaysSuccess _skipIf="true"/></Sequence>')
    tree.root_blackboard().set("s", False)
    async with tree:
        assert await tree.tick_once() is SKIPPED
        assert tree.root_node.status is IDLE
        tree.root_blackboard().set("s", True)
        assert await tree.tick_once() is SUCCESS


async def test_halt_tree_runs_on_halted_once_on_running_nodes_only() -> None:
    Twice.halts = 0
    tree = make(
        '<Sequence _onHalted="seq:=1"><AlwaysSuccess _onHalted="idle:=1"/>'
        '<Twice _onHalted="run:=run+1"/></Sequence>',
        Twice=Twice,
    )
    bb = tree.root_blackboard()
    bb.set("run", 0)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
    assert bb.get("run") == 1
    assert bb.get("seq") == 1
    assert "idle" not in bb
    assert Twice.halts == 1
    assert all(node.status is IDLE for node in tree.iter_nodes())


async def test_halt_tree_on_a_tree_never_ticked_runs_no_on_halted() -> None:
    tree = make('<Sequence><AlwaysSuccess _onHalted="h:=1"/></Sequence>')
    async with tree:
        await tree.halt_tree()
    assert "h" not in tree.root_blackboard()


async def test_leaving_the_scope_halts_running_nodes() -> None:
    Twice.halts = 0
    tree = make('<Twice _onHalted="h:=1"/>', Twice=Twice)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
    assert Twice.halts == 1
    assert tree.root_blackboard().get("h") == 1


async def test_user_exception_leaves_the_scope_unwrapped() -> None:
    tree = make("<AlwaysSuccess/>")
    with pytest.raises(KeyError):
        async with tree:
            raise KeyError("mine")


async def test_tick_while_running_polls_stateful_nodes_every_sleep() -> None:
    tree = make("<Twice/>", Twice=Twice)
    with anyio.fail_after(5):
        assert await tree.tick_while_running(sleep=0.001) is SUCCESS


async def test_tick_while_running_without_sleep_waits_for_wake_ups_only() -> None:
    factory = aiobt.BehaviorTreeFactory()
    ticks: list[int] = []

    def count(node: Any) -> NodeStatus:
        ticks.append(1)
        return SUCCESS

    async def slow(node: Any) -> bool:
        await anyio.sleep(0.05)
        return True

    factory.register_simple_condition("Count", count)
    factory.register_simple_action("Slow", slow)
    tree = factory.create_tree_from_text(
        wrap("<ReactiveSequence><Count/><Slow/></ReactiveSequence>")
    )
    assert await tree.tick_while_running(sleep=None) is SUCCESS
    # one tick to start, one when the task finished: nothing polled in between
    assert len(ticks) == 2


async def test_external_wake_up_ticks_at_once() -> None:
    tree = make('<Precondition if="go" else="RUNNING"><AlwaysSuccess/></Precondition>')
    bb = tree.root_blackboard()
    bb.set("go", False)

    async def later() -> None:
        await anyio.sleep(0.01)
        bb.set("go", True)
        tree.emit_wake_up()

    async with anyio.create_task_group() as group:
        group.start_soon(later)
        with anyio.fail_after(5):  # sleep=None: only the wake-up can end this
            status = await tree.tick_while_running(sleep=None)
    assert status is SUCCESS


async def test_std_cout_logger_prints_name_prev_new() -> None:
    tree = make("<Sequence><AlwaysSuccess/></Sequence>")
    out = io.StringIO()
    aiobt.StdCoutLogger(tree, stream=out)
    async with tree:
        await tree.tick_once()
    lines = out.getvalue().splitlines()
    assert lines[0].split() == ["Sequence", "IDLE", "->", "RUNNING"]
    assert lines[-1].split() == ["Sequence", "SUCCESS", "->", "IDLE"]


async def test_logger_can_be_disabled_and_closed() -> None:
    tree = make("<AlwaysSuccess/>")
    recorder = Recorder(tree)
    recorder.enabled = False
    async with tree:
        await tree.tick_once()
        assert recorder.take() == []
        recorder.enabled = True
        recorder.transition_to_idle = False
        await tree.tick_once()
        assert recorder.take() == ["AlwaysSuccess IDLE->SUCCESS"]
        recorder.close()
        await tree.tick_once()
        assert recorder.take() == []


def test_apply_visitor_walks_every_node_in_preorder() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_behavior_tree_from_text(
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<BehaviorTree ID="Main"><Sequence><SubTree ID="Sub"/><AlwaysFailure/></Sequence>'
        "</BehaviorTree>"
        '<BehaviorTree ID="Sub"><Inverter><AlwaysSuccess/></Inverter></BehaviorTree></root>'
    )
    tree = factory.create_tree()
    paths: list[str] = []
    tree.apply_visitor(lambda node: paths.append(node.full_path))
    assert paths == [
        "Sequence::1",
        "Sub::2",
        "Sub::2/Inverter::3",
        "Sub::2/AlwaysSuccess::4",
        "AlwaysFailure::5",
    ]
    assert [info.instance_name for info in tree.subtrees] == ["", "Sub::2"]


def test_root_blackboard_is_the_one_given() -> None:
    bb = aiobt.Blackboard.create()
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(wrap("<AlwaysSuccess/>"), bb)
    assert tree.root_blackboard() is bb


async def test_run_is_event_driven_tick_while_running() -> None:
    factory = aiobt.BehaviorTreeFactory()

    @factory.action("Work")
    async def work(node: Any) -> bool:
        await anyio.sleep(0.001)
        return False

    tree = factory.create_tree_from_text(wrap("<Work/>"))
    with anyio.fail_after(5):
        assert await tree.run() is FAILURE


async def test_deep_chain_ticks_without_recursion_error() -> None:
    depth = 900
    tree = make("<Inverter>" * depth + "<AlwaysSuccess/>" + "</Inverter>" * depth)
    async with tree:
        assert await tree.tick_once() is SUCCESS  # an even number of inversions


async def test_blackboard_write_from_another_task_wakes_the_tree() -> None:
    tree = make('<Precondition if="go" else="RUNNING"><AlwaysSuccess/></Precondition>')
    bb = tree.root_blackboard()
    bb.set("go", False)

    async def later() -> None:
        await anyio.sleep(0.01)
        bb.set("go", True)  # no explicit wake-up: the write itself wakes the tree

    async with anyio.create_task_group() as group:
        group.start_soon(later)
        with anyio.fail_after(5):
            assert await tree.tick_while_running(sleep=None) is SUCCESS


class Writer(aiobt.StatefulActionNode):
    """RUNNING forever, writing its output on every tick."""

    ports = (aiobt.output_port("out", int),)
    runs = 0

    def on_start(self) -> NodeStatus:
        self.set_output("out", 1)
        return RUNNING

    def on_running(self) -> NodeStatus:
        type(self).runs += 1
        self.set_output("out", 2)
        return RUNNING


async def test_blackboard_writes_inside_a_tick_do_not_retick() -> None:
    Writer.runs = 0
    tree = make('<Writer out="{x}"/>', Writer=Writer)
    recorder = Recorder(tree)
    async with tree:
        tree.root_blackboard().set("x", 0)  # a write before the tick is served by the tick
        assert await tree.tick_once() is RUNNING
        assert await tree.tick_once() is RUNNING
    assert tree.root_blackboard().get("x") == 2
    assert Writer.runs == 1  # one tick per tick_once: its own writes asked for nothing
    assert recorder.take()[0] == "Writer IDLE->RUNNING"


async def test_waiting_on_tasks_does_not_poll_even_with_a_sleep() -> None:
    factory = aiobt.BehaviorTreeFactory()
    ticks: list[int] = []

    async def slow(node: Any) -> bool:
        await anyio.sleep(0.2)
        return True

    factory.register_simple_action("Slow", slow)
    tree = factory.create_tree_from_text(
        wrap("<Sequence><Inverter><AlwaysFailure/></Inverter><SubTree ID='S'/></Sequence>")
        .replace(
            "</root>", "<BehaviorTree ID='S'><Sequence><Slow/></Sequence></BehaviorTree></root>"
        )
        .replace('<root BTCPP_format="4">', '<root BTCPP_format="4" main_tree_to_execute="Main">')
    )
    root = tree.root_node
    original = root.execute_tick  # a Sequence's tick() is fused into its execute_tick()

    def counting_tick() -> NodeStatus:
        ticks.append(1)
        return original()

    root.execute_tick = counting_tick  # type: ignore[method-assign]
    assert await tree.tick_while_running(sleep=0.001) is SUCCESS
    assert len(ticks) == 2  # 0.2 s at a 1 ms poll would be ~200 ticks


class ReturnsIdle(aiobt.SyncActionNode):
    def tick(self) -> NodeStatus:
        return IDLE


async def test_root_leaf_returning_idle_is_an_error_not_a_hang() -> None:
    tree = make("<ReturnsIdle/>", ReturnsIdle=ReturnsIdle)
    with anyio.fail_after(5), pytest.raises(aiobt.LogicError, match="not allowed to set"):
        await tree.tick_while_running()
