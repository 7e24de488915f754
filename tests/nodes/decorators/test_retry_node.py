"""RetryUntilSuccessful: the child runs again after each failure, up to num_attempts times."""

from __future__ import annotations

from typing import Any

import pytest

import aiobt
from aiobt import Blackboard, NodeStatus
from aiobt.nodes.leaf import ConditionNode

from ._helpers import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Leaves, Step, statuses, wrap


def _tree(factory: aiobt.BehaviorTreeFactory, attempts: str, child: str = '<C name="c"/>') -> Any:
    return factory.create_tree_from_text(
        wrap(f'<RetryUntilSuccessful num_attempts="{attempts}">{child}</RetryUntilSuccessful>')
    )


@pytest.mark.parametrize(
    ("step", "expected"),
    [
        # A synchronous failure with attempts left yields: RUNNING, and a wake-up.
        ("e", [RUNNING, RUNNING, FAILURE]),
        # tick_once consumes the wake-ups: three attempts in one call (spec §9.5 #62).
        ("o", [FAILURE]),
    ],
)
async def test_retry_sync_failures_yield_between_attempts(
    step: Step, expected: list[NodeStatus]
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = _tree(factory, "3")
    async with tree:
        assert await statuses(tree, len(expected), step) == expected
    assert leaves["c"].counters() == {"ticks": 3}


@pytest.mark.parametrize(
    ("child", "expected", "ticks"),
    [
        ([SUCCESS], [SUCCESS, SUCCESS], 2),
        ([FAILURE, SUCCESS], [RUNNING, SUCCESS], 2),
        ([FAILURE, FAILURE, SUCCESS], [RUNNING, RUNNING, SUCCESS], 3),
    ],
)
async def test_retry_success_ends_the_run(
    child: list[NodeStatus], expected: list[NodeStatus], ticks: int
) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", *child)
    tree = _tree(factory, "3")
    async with tree:
        assert await statuses(tree, len(expected)) == expected
    assert leaves["c"].counters() == {"ticks": ticks}


async def test_retry_after_a_running_child_the_next_attempt_starts_in_the_same_tick() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    # attempt 1: RUNNING then FAILURE; attempt 2 starts in that same tick: RUNNING, SUCCESS.
    leaves.action("A", RUNNING, FAILURE, RUNNING, SUCCESS)
    tree = _tree(factory, "3", '<A name="a"/>')
    async with tree:
        assert await statuses(tree, 3) == [RUNNING, RUNNING, SUCCESS]
    assert leaves["a"].counters() == {"starts": 2, "runs": 2, "halts": 0}


@pytest.mark.parametrize("attempts", ["0", "-2"])
async def test_retry_zero_or_below_minus_one_fails_without_ticking(attempts: str) -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", SUCCESS)
    tree = _tree(factory, attempts)
    async with tree:
        assert await statuses(tree, 2) == [FAILURE, FAILURE]
    assert leaves.counters() == {}


async def test_retry_minus_one_retries_forever() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = _tree(factory, "-1")
    async with tree:
        assert await statuses(tree, 40) == [RUNNING] * 40
    assert leaves["c"].counters() == {"ticks": 40}


async def test_retry_reads_num_attempts_again_after_each_failure() -> None:
    """The child's _onFailure lowers the limit; the same tick sees it (BT.CPP re-reads)."""
    bb = Blackboard.create()
    bb.set("n", 5)
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = factory.create_tree_from_text(
        wrap(
            '<RetryUntilSuccessful num_attempts="{n}">'
            '<C name="c" _onFailure="n = 1"/></RetryUntilSuccessful>'
        ),
        bb,
    )
    async with tree:
        assert await tree.tick_exactly_once() is FAILURE
    assert leaves["c"].counters() == {"ticks": 1}


async def test_retry_failed_re_read_keeps_the_value_of_the_tick() -> None:
    bb = Blackboard.create()
    bb.set("n", "2")  # a generic (string) entry, so that a script can store 'oops' in it
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = factory.create_tree_from_text(
        wrap(
            '<RetryUntilSuccessful num_attempts="{n}">'
            '<C name="c" _onFailure="n = \'oops\'"/></RetryUntilSuccessful>'
        ),
        bb,
    )
    async with tree:
        # The re-read fails ('oops' is no integer): 2 is kept, one attempt is left.
        assert await tree.tick_exactly_once() is RUNNING
        with pytest.raises(aiobt.NodeExecutionError, match=r"Missing parameter \[num_attempts\]"):
            await tree.tick_exactly_once()


async def test_retry_missing_num_attempts_entry_is_a_tick_error() -> None:
    # Without the port at all it is a load error: tests/xml/test_lint.py.
    xml = '<RetryUntilSuccessful num_attempts="{n}"><C name="c"/></RetryUntilSuccessful>'
    factory = aiobt.BehaviorTreeFactory()
    Leaves(factory).condition("C", SUCCESS)
    tree = factory.create_tree_from_text(wrap(xml))
    async with tree:
        with pytest.raises(aiobt.NodeExecutionError) as info:
            await tree.tick_exactly_once()
    assert info.value.original_message == "Missing parameter [num_attempts] in RetryNode"
    assert info.value.registration_id == "RetryUntilSuccessful"


async def test_retry_skipped_child_is_reset_and_retry_skips() -> None:
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = _tree(factory, "3", '<C name="c" _skipIf="true"/>')
    async with tree:
        assert await statuses(tree, 2) == [SKIPPED, SKIPPED]
        assert tree.root_node.status is IDLE
    assert leaves.counters() == {}


async def test_retry_skipped_child_ends_the_run_at_the_root() -> None:
    """Differs from BT.CPP (which keeps the attempts): fail, skip, then two new attempts."""
    bb = Blackboard.create()
    bb.set("s", False)
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = factory.create_tree_from_text(
        wrap(
            '<RetryUntilSuccessful num_attempts="2"><C name="c" _skipIf="s"/>'
            "</RetryUntilSuccessful>"
        ),
        bb,
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING  # attempt 1 failed
        bb.set("s", True)
        assert await tree.tick_exactly_once() is SKIPPED  # the run ends: attempts 0
        bb.set("s", False)
        assert await statuses(tree, 2) == [RUNNING, FAILURE]
    assert leaves["c"].counters() == {"ticks": 3}


async def test_retry_skipped_in_a_sequence_next_run_starts_from_zero() -> None:
    bb = Blackboard.create()
    bb.set("s", False)
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.condition("C", FAILURE)
    tree = factory.create_tree_from_text(
        wrap(
            '<Sequence><RetryUntilSuccessful num_attempts="2"><C name="c" _skipIf="s"/>'
            "</RetryUntilSuccessful><AlwaysSuccess/></Sequence>"
        ),
        bb,
    )
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING  # attempt 1 failed
        bb.set("s", True)
        assert await tree.tick_exactly_once() is SUCCESS  # skipped; the Sequence completes
        bb.set("s", False)
        assert await tree.tick_exactly_once() is RUNNING  # a new run: attempt 1 again
        assert await tree.tick_exactly_once() is FAILURE
    assert leaves["c"].counters() == {"ticks": 3}


async def test_retry_halt_resets_the_attempts() -> None:
    """The conformance case halt_retry_resets_count."""
    factory = aiobt.BehaviorTreeFactory()
    leaves = Leaves(factory)
    leaves.action("A", RUNNING, FAILURE, RUNNING, RUNNING, FAILURE, RUNNING, FAILURE)
    tree = _tree(factory, "2", '<A name="a"/>')
    async with tree:
        assert await statuses(tree, 2, "o") == [RUNNING, RUNNING]
        await tree.halt_tree()
        assert await statuses(tree, 3, "o") == [RUNNING, RUNNING, FAILURE]
    assert leaves["a"].counters() == {"starts": 4, "runs": 3, "halts": 1}


class _ReturnsIdle(ConditionNode):
    def tick(self) -> NodeStatus:
        return IDLE


async def test_retry_child_returning_idle_is_an_error() -> None:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_node_type("Idle", _ReturnsIdle)
    tree = _tree(factory, "2", "<Idle/>")
    async with tree:
        with pytest.raises(
            aiobt.NodeExecutionError,
            match=r"A children should not return IDLE|not allowed to set manually",
        ):
            await tree.tick_exactly_once()
