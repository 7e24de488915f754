"""SkipUnlessUpdated / WaitValueUpdate: the child runs only after the entry was written."""

from __future__ import annotations

from typing import Any

import pytest

import aiobt
from aiobt import Blackboard

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, statuses, wrap


def _make(body: str, bb: Blackboard | None = None) -> tuple[Any, Leaves]:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    leaves.action("A", RUNNING, RUNNING, SUCCESS)
    return factory.create_tree_from_text(wrap(body), bb), leaves


@pytest.mark.parametrize(
    ("decorator", "not_updated"), [("SkipUnlessUpdated", SKIPPED), ("WaitValueUpdate", RUNNING)]
)
async def test_updated_child_runs_once_per_write(decorator: str, not_updated: object) -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    tree, leaves = _make(f'<{decorator} entry="{{a}}"><C name="c"/></{decorator}>', bb)
    async with tree:
        # Written before the first check: counts as updated.
        assert await statuses(tree, 3) == [SUCCESS, not_updated, not_updated]
        bb.set("a", 1)  # the same value: still a write
        assert await statuses(tree, 2) == [SUCCESS, not_updated]
    assert leaves["c"].counters() == {"ticks": 2}


@pytest.mark.parametrize(
    ("decorator", "not_updated"), [("SkipUnlessUpdated", SKIPPED), ("WaitValueUpdate", RUNNING)]
)
async def test_updated_missing_or_never_written_entry_is_not_updated(
    decorator: str, not_updated: object
) -> None:
    tree, leaves = _make(f'<{decorator} entry="{{a}}"><C name="c"/></{decorator}>')
    async with tree:
        # `entry="{a}"` declared the entry when the tree was built; it was never written.
        assert await statuses(tree, 2) == [not_updated, not_updated]
        tree.root_blackboard().unset("a")
        assert await tree.tick_exactly_once() is not_updated
    assert leaves.counters() == {}


async def test_wait_value_update_waits_until_an_external_write() -> None:
    """Spec §9.5 #70: RUNNING, RUNNING, then SUCCESS after a write, then RUNNING."""
    tree, leaves = _make('<WaitValueUpdate entry="a"><C name="c"/></WaitValueUpdate>')
    async with tree:
        assert await statuses(tree, 2) == [RUNNING, RUNNING]
        tree.root_blackboard().set("a", 5)
        assert await statuses(tree, 2) == [SUCCESS, RUNNING]
    assert leaves["c"].counters() == {"ticks": 1}


async def test_updated_bare_key_and_braces_are_the_same_entry() -> None:
    bb = Blackboard.create()
    bb.set("goal", "x")
    tree, leaves = _make('<SkipUnlessUpdated entry="goal"><C name="c"/></SkipUnlessUpdated>', bb)
    async with tree:
        assert await statuses(tree, 2) == [SUCCESS, SKIPPED]
    assert leaves["c"].counters() == {"ticks": 1}


async def test_updated_running_child_is_ticked_without_checking_the_entry() -> None:
    bb = Blackboard.create()
    bb.set("a", 1)
    tree, leaves = _make('<SkipUnlessUpdated entry="{a}"><A name="a1"/></SkipUnlessUpdated>', bb)
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
        assert await tree.tick_exactly_once() is SKIPPED
    assert leaves["a1"].counters() == {"starts": 1, "runs": 2, "halts": 0}


async def test_updated_in_a_fallback_a_skip_lets_the_next_child_run() -> None:
    tree, leaves = _make(
        '<Fallback><SkipUnlessUpdated entry="missing"><C name="c"/></SkipUnlessUpdated>'
        "<AlwaysFailure/></Fallback>"
    )
    async with tree:
        assert await tree.tick_exactly_once() is FAILURE
    assert leaves.counters() == {}


async def test_updated_halt_halts_the_child_and_keeps_the_last_sequence_id() -> None:
    """The BT.CPP 4.9 fix: halt resets the child; an old write does not count again."""
    bb = Blackboard.create()
    bb.set("a", 1)
    tree, leaves = _make('<WaitValueUpdate entry="{a}"><A name="a1"/></WaitValueUpdate>', bb)
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        await tree.halt_tree()
        assert leaves["a1"].status is IDLE
        assert tree.root_node.status is IDLE
        assert await tree.tick_exactly_once() is RUNNING  # not updated: the child waits
    assert leaves["a1"].counters() == {"starts": 1, "runs": 0, "halts": 1}


@pytest.mark.parametrize("entry", ["", None])
def test_updated_missing_entry_port_fails_the_load(entry: str | None) -> None:
    attr = "" if entry is None else f'entry="{entry}"'
    with pytest.raises(aiobt.LogicError, match="Missing port 'entry' in check"):
        _make(f'<SkipUnlessUpdated name="check" {attr}><C name="c"/></SkipUnlessUpdated>')


async def test_updated_is_reached_through_subtree_remapping() -> None:
    """The conformance case entry_updates_initialized, reduced."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = factory.create_tree_from_text(
        wrap(
            '<Sequence><Script code="A:=1"/><SubTree ID="Check" _autoremap="true"/></Sequence>',
            '<BehaviorTree ID="Check"><SkipUnlessUpdated entry="A"><C name="c"/>'
            "</SkipUnlessUpdated></BehaviorTree>",
        )
    )
    async with tree:
        assert await tree.tick_exactly_once() is SUCCESS
        assert await tree.tick_exactly_once() is SUCCESS  # written again by the Script
    assert leaves["c"].counters() == {"ticks": 2}
