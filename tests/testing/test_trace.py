"""TransitionRecorder: the ``"NAME PREV->NEW"`` lines, grouped per call, and ``wrap_main``."""

from __future__ import annotations

import aiobt
from aiobt import NodeStatus
from aiobt.testing import (
    MAIN_TREE_ID,
    ScriptedAction,
    ScriptedCoroAction,
    TransitionRecorder,
    register_scripted,
    wrap_main,
)

XML = wrap_main("<Sequence><AlwaysSuccess/><Move/></Sequence>")


def make_tree() -> aiobt.Tree:
    factory = aiobt.BehaviorTreeFactory()
    register_scripted(factory, "Move", ScriptedAction, returns=["RUNNING", "SUCCESS"])
    return factory.create_tree_from_text(XML)


async def test_recorder_groups_the_lines_per_tick_call() -> None:
    tree = make_tree()
    recorder = TransitionRecorder(tree)
    async with tree:
        await tree.tick_once()
        await tree.tick_once()
    assert recorder.ticks == [
        ["Sequence IDLE->RUNNING", "AlwaysSuccess IDLE->SUCCESS", "Move IDLE->RUNNING"],
        [
            "Move RUNNING->SUCCESS",
            "AlwaysSuccess SUCCESS->IDLE",
            "Move SUCCESS->IDLE",
            "Sequence RUNNING->SUCCESS",
            "Sequence SUCCESS->IDLE",
        ],
    ]
    assert recorder.step_calls == ["tick_once", "tick_once"]
    assert recorder.lines == [line for tick in recorder.ticks for line in tick]


async def test_halt_tree_is_a_step_but_not_a_tick() -> None:
    tree = make_tree()
    recorder = TransitionRecorder(tree)
    async with tree:
        await tree.tick_exactly_once()
        await tree.halt_tree()
    assert recorder.step_calls == ["tick_exactly_once", "halt_tree"]
    assert recorder.steps[1] == [
        "AlwaysSuccess SUCCESS->IDLE",
        "Move RUNNING->IDLE",
        "Sequence RUNNING->IDLE",
    ]
    assert len(recorder.ticks) == 1


async def test_changes_outside_any_call_wait_in_current() -> None:
    """Leaving ``async with tree`` halts the RUNNING nodes: those lines are in ``current``."""
    tree = make_tree()
    recorder = TransitionRecorder(tree)
    async with tree:
        await tree.tick_once()
    assert recorder.current == [
        "AlwaysSuccess SUCCESS->IDLE",
        "Move RUNNING->IDLE",
        "Sequence RUNNING->IDLE",
    ]


async def test_take_groups_by_hand() -> None:
    tree = make_tree()
    recorder = TransitionRecorder(tree, transition_to_idle=False)
    async with tree:
        await tree.tick_once()
        first = recorder.take()
        await tree.tick_once()
        second = recorder.take()
    assert first == ["Sequence IDLE->RUNNING", "AlwaysSuccess IDLE->SUCCESS", "Move IDLE->RUNNING"]
    assert second == ["Move RUNNING->SUCCESS", "Sequence RUNNING->SUCCESS"]
    assert recorder.take() == []


async def test_tick_while_running_is_one_step_labelled_by_paths() -> None:
    tree = make_tree()
    recorder = TransitionRecorder(tree, use_path=True, transition_to_idle=False)
    # A stateful action is polled: tick_while_running(), not the event-driven run().
    assert await tree.tick_while_running() is NodeStatus.SUCCESS
    assert recorder.steps == [
        [
            "Sequence::1 IDLE->RUNNING",
            "AlwaysSuccess::2 IDLE->SUCCESS",
            "Move::3 IDLE->RUNNING",
            "Move::3 RUNNING->SUCCESS",
            "Sequence::1 RUNNING->SUCCESS",
        ]
    ]
    assert recorder.step_calls == ["tick_while_running"]


async def test_two_recorders_and_close() -> None:
    tree = make_tree()
    with TransitionRecorder(tree) as first:
        second = TransitionRecorder(tree)
        async with tree:
            await tree.tick_once()
    async with tree:
        await tree.tick_once()
    assert len(first.steps) == 1
    assert len(second.steps) == 2
    second.clear()
    assert (second.lines, second.steps, second.current) == ([], [], [])


async def test_recorder_sees_coroutine_actions_finish() -> None:
    factory = aiobt.BehaviorTreeFactory()
    register_scripted(factory, "Drive", ScriptedCoroAction, steps=[(2.0, "FAILURE")])
    tree = factory.create_tree_from_text(wrap_main("<Inverter><Drive/></Inverter>"))
    recorder = TransitionRecorder(tree, transition_to_idle=False)
    assert await tree.run() is NodeStatus.SUCCESS  # run() calls tick_while_running(): one step
    assert recorder.ticks == [
        [
            "Inverter IDLE->RUNNING",
            "Drive IDLE->RUNNING",
            "Drive RUNNING->FAILURE",
            "Inverter RUNNING->SUCCESS",
        ]
    ]


def test_wrap_main_makes_a_whole_document_with_subtrees() -> None:
    sub = '<BehaviorTree ID="Sub"><AlwaysFailure/></BehaviorTree>'
    xml = wrap_main('<Inverter><SubTree ID="Sub"/></Inverter>', sub)
    assert xml.startswith(f'<root BTCPP_format="4" main_tree_to_execute="{MAIN_TREE_ID}">')
    factory = aiobt.BehaviorTreeFactory()
    tree = factory.create_tree_from_text(xml)
    assert [info.tree_id for info in tree.subtrees] == [MAIN_TREE_ID, "Sub"]
    other = wrap_main("<AlwaysSuccess/>", main_tree_id="Other")
    assert aiobt.BehaviorTreeFactory().create_tree_from_text(other).subtrees[0].tree_id == "Other"
