"""LoopInt / LoopDouble / LoopString / LoopBool: one queue element per iteration."""

from __future__ import annotations

from collections import deque
from typing import Any

import pytest

import aiobt
from aiobt import Blackboard, NodeStatus
from aiobt.blackboard import EMPTY

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Recorder, statuses, wrap


def _make(body: str, bb: Blackboard | None = None, *returns: NodeStatus) -> tuple[Any, Leaves]:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", *(returns or (SUCCESS,)))
    leaves.action("A", RUNNING, SUCCESS)
    return factory.create_tree_from_text(wrap(body), bb), leaves


@pytest.mark.parametrize(
    ("loop", "queue", "values"),
    [
        ("LoopInt", "1;2;3", [1, 2, 3]),
        ("LoopDouble", "1.5;2", [1.5, 2.0]),
        ("LoopString", "a;b", ["a", "b"]),
        ("LoopBool", "true;0;False", [True, False, False]),
    ],
)
async def test_loop_pops_one_literal_value_per_tick(
    loop: str, queue: str, values: list[object]
) -> None:
    """RUNNING for each element, then SUCCESS when empty (spec §9.5 #69)."""
    seen: list[object] = []
    factory = aiobt.BehaviorTreeFactory()

    def record(node: Any) -> NodeStatus:
        seen.append(node.config.blackboard.get("v"))
        return SUCCESS

    factory.register_simple_action("Record", record)
    tree = factory.create_tree_from_text(
        wrap(f'<{loop} queue="{queue}" value="{{v}}"><Record/></{loop}>')
    )
    async with tree:
        expected = [RUNNING] * len(values) + [SUCCESS]
        assert await statuses(tree, len(expected), "o") == expected
    assert seen == values
    assert [type(v) for v in seen] == [type(v) for v in values]


@pytest.mark.parametrize(
    ("if_empty", "expected"),
    [("", SUCCESS), ('if_empty="FAILURE"', FAILURE), ('if_empty="SKIPPED"', SKIPPED)],
)
async def test_loop_empty_queue_returns_if_empty(if_empty: str, expected: NodeStatus) -> None:
    tree, leaves = _make(f'<LoopInt queue="" {if_empty} value="{{v}}"><C name="c"/></LoopInt>')
    recorder = Recorder(tree)
    async with tree:
        assert await tree.tick_exactly_once() is expected
        assert tree.root_blackboard().get_entry("v").value is EMPTY
    assert leaves.counters() == {}
    if expected is not SKIPPED:
        assert recorder.take()[0] == f"LoopInt IDLE->{expected.name}"


@pytest.mark.parametrize(
    ("if_empty", "last"), [('if_empty="FAILURE"', FAILURE), ('if_empty="SKIPPED"', SKIPPED)]
)
async def test_loop_if_empty_after_the_last_element(if_empty: str, last: NodeStatus) -> None:
    tree, leaves = _make(f'<LoopInt queue="4;5" {if_empty}><C name="c"/></LoopInt>')
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, last]
    assert leaves["c"].counters() == {"ticks": 2}


async def test_loop_child_failure_stops_the_loop() -> None:
    """The conformance case loop_child_failure_stops."""
    tree, leaves = _make(
        '<LoopInt queue="1;2;3;4;5" value="{val}"><C name="c"/></LoopInt>',
        None,
        SUCCESS,
        SUCCESS,
        FAILURE,
    )
    async with tree:
        assert await tree.tick_while_running() is FAILURE
        assert tree.root_blackboard().get("val") == 3
    assert leaves["c"].counters() == {"ticks": 3}


async def test_loop_running_child_is_ticked_again_without_popping() -> None:
    tree, leaves = _make('<LoopInt queue="7;8" value="{v}"><A name="a"/></LoopInt>')
    async with tree:
        bb = tree.root_blackboard()
        assert await tree.tick_exactly_once() is RUNNING  # a starts with 7
        assert bb.get("v") == 7
        assert await tree.tick_exactly_once() is RUNNING  # a succeeds, 7 is done
        assert bb.get("v") == 7
        assert await tree.tick_exactly_once() is RUNNING  # 8 popped, a is started again
        assert bb.get("v") == 8
    assert leaves["a"].counters() == {"starts": 2, "runs": 1, "halts": 0}


async def test_loop_skipped_child_consumes_the_element_and_runs_on() -> None:
    tree, leaves = _make('<LoopInt queue="1;2"><C name="c" _skipIf="true"/></LoopInt>')
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
    assert leaves.counters() == {}


async def test_loop_static_queue_is_copied_for_each_run() -> None:
    """The conformance case loop_restart_after_completion."""
    tree, leaves = _make('<LoopInt queue="1;2;3" value="{val}"><C name="c"/></LoopInt>')
    async with tree:
        assert await tree.tick_while_running() is SUCCESS
        await tree.halt_tree()
        assert await tree.tick_while_running() is SUCCESS
        assert tree.root_blackboard().get("val") == 3
    assert leaves["c"].counters() == {"ticks": 6}


async def test_loop_halt_restarts_the_static_queue() -> None:
    tree, _ = _make('<LoopInt queue="1;2;3" value="{v}"><C name="c"/></LoopInt>')
    async with tree:
        bb = tree.root_blackboard()
        assert await statuses(tree, 2) == [RUNNING, RUNNING]
        await tree.halt_tree()
        assert await tree.tick_exactly_once() is RUNNING
        assert bb.get("v") == 1


async def test_loop_deque_entry_is_popped_in_place() -> None:
    queue: deque[int] = deque([1, 2, 3])
    bb = Blackboard.create()
    bb.set("q", queue)
    tree, leaves = _make('<LoopInt queue="{q}" value="{v}"><C name="c"/></LoopInt>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        assert list(queue) == [2, 3]
        queue.append(9)  # shared: a value added from outside is looped over too
        assert await statuses(tree, 4) == [RUNNING, RUNNING, RUNNING, SUCCESS]
        assert bb.get("v") == 9
    assert not queue
    assert leaves["c"].counters() == {"ticks": 4}


@pytest.mark.parametrize("container", [list, tuple])
async def test_loop_list_entry_is_copied_once_per_run(container: type) -> None:
    values = container([4, 5])
    bb = Blackboard.create()
    bb.set("q", values)
    tree, leaves = _make('<LoopInt queue="{q}" value="{v}"><C name="c"/></LoopInt>', bb)
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
        assert list(values) == [4, 5]  # untouched
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]  # copied again
    assert leaves["c"].counters() == {"ticks": 4}


async def test_loop_string_entry_is_parsed_on_the_first_read_of_a_run() -> None:
    """Queue from a Script string ``'4;5'`` (spec §9.5 #69)."""
    tree, leaves = _make(
        "<Sequence><Script code=\"q := '4;5'\"/>"
        '<LoopInt queue="{q}" value="{v}"><C name="c"/></LoopInt></Sequence>'
    )
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
        assert tree.root_blackboard().get("v") == 5
    assert leaves["c"].counters() == {"ticks": 2}


@pytest.mark.parametrize(
    ("setup", "got"),
    [('<Script code="q := 5"/>', "int"), ("", "an empty entry")],
    ids=["number", "empty"],
)
async def test_loop_entry_of_another_kind_is_a_tick_error(setup: str, got: str) -> None:
    tree, _ = _make(
        f'<Sequence>{setup}<LoopInt queue="{{q}}" value="{{v}}"><C name="c"/></LoopInt></Sequence>'
    )
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == (
        f"LoopInt: port 'queue' must contain a deque, a list, a tuple or a ';' string "
        f"(the entry [q] holds {got})"
    )


async def test_loop_string_entry_with_a_bad_element_is_a_tick_error() -> None:
    tree, _ = _make(
        "<Sequence><Script code=\"q := '1;x'\"/>"
        '<LoopInt queue="{q}"><C name="c"/></LoopInt></Sequence>'
    )
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError, match="LoopInt: port 'queue'"):
            await tree.tick_exactly_once()


def test_loop_bad_literal_element_fails_the_load() -> None:
    with pytest.raises(aiobt.LogicError, match='"queue" and value "1;x" can not be converted'):
        _make('<LoopInt queue="1;x"><C name="c"/></LoopInt>')


def test_loop_missing_queue_fails_the_load() -> None:
    """The conformance case load_loop_missing_queue."""
    with pytest.raises(aiobt.LogicError, match=r"Missing port \[queue\] in LoopInt"):
        _make('<LoopInt value="{v}"><C name="c"/></LoopInt>')


async def test_loop_bad_if_empty_is_an_error_when_the_queue_is_empty() -> None:
    tree, leaves = _make('<LoopInt queue="1" if_empty="MAYBE"><C name="c"/></LoopInt>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == "Missing parameter [if_empty] in LoopInt"
    assert leaves["c"].counters() == {"ticks": 1}


async def test_loop_without_value_port_still_loops() -> None:
    tree, leaves = _make('<LoopString queue="a;b"><C name="c"/></LoopString>')
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
    assert leaves["c"].counters() == {"ticks": 2}


async def test_loop_skipped_at_the_end_starts_a_new_run_at_the_root() -> None:
    """Differs from BT.CPP (which stays RUNNING and skips again): after SKIPPED the node
    is IDLE, and the next tick starts a new run with a fresh copy of the queue."""
    tree, leaves = _make('<LoopInt queue="1" if_empty="SKIPPED"><C name="c"/></LoopInt>')
    async with tree:
        assert await statuses(tree, 4) == [RUNNING, SKIPPED, RUNNING, SKIPPED]
        assert tree.root_node.status is IDLE
    assert leaves["c"].counters() == {"ticks": 2}


async def test_loop_skipped_at_the_end_in_a_sequence_starts_over() -> None:
    tree, leaves = _make(
        '<Sequence><LoopInt queue="1" if_empty="SKIPPED"><C name="c"/></LoopInt>'
        "<AlwaysSuccess/></Sequence>"
    )
    async with tree:
        assert await statuses(tree, 4) == [RUNNING, SUCCESS, RUNNING, SUCCESS]
    assert leaves["c"].counters() == {"ticks": 2}


async def test_loop_halt_halts_the_running_child() -> None:
    tree, leaves = _make('<LoopInt queue="1;2"><A name="a"/></LoopInt>')
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert leaves["a"].status is IDLE
    assert leaves["a"].counters() == {"starts": 1, "runs": 0, "halts": 1}


async def test_loop_missing_entry_is_a_tick_error() -> None:
    tree, _ = _make('<LoopInt queue="{q}"><C name="c"/></LoopInt>')
    async with tree:
        tree.root_blackboard().unset("q")  # declared when the tree was built; now gone
        with pytest.raises(aiobt.NodeExecutionError, match=r"the entry \[q\] holds an empty"):
            await tree.tick_exactly_once()
