"""The cancel scope of a coroutine action's run: on asyncio a halt creates it around the
scopes the task entered (``aiobt/_tasks/_asyncio.py``) instead of the task entering it
first thing. Each case runs that way, the entered way (``LAZY_SCOPES`` off, what another
anyio would get) and on trio, and must see the same: anyio's level cancellation, the
action's own shields and scopes honoured, the halt told from other cancellations.
"""

from __future__ import annotations

from collections.abc import Callable, Coroutine, Iterator
from typing import Any

import anyio
import anyio.lowlevel
import pytest

import aiobt
from aiobt import NodeStatus
from aiobt._tasks import _asyncio
from aiobt.testing import VirtualClock, wrap_main

RUNNING = NodeStatus.RUNNING

Action = Callable[[Any], Coroutine[Any, Any, object]]


@pytest.fixture(
    params=[
        pytest.param(("asyncio", True), id="asyncio-lazy"),
        pytest.param(("asyncio", False), id="asyncio-entered"),
        pytest.param(("trio", True), id="trio"),
    ]
)
def anyio_backend(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    backend, lazy = request.param
    monkeypatch.setattr(_asyncio, "LAZY_SCOPES", lazy)
    yield VirtualClock().anyio_backend(backend)


async def halted(action: Action, events: list[str], *, checkpoints: int = 0) -> list[str]:
    """Tick ``action`` once, let it run ``checkpoints`` loop steps, halt the tree."""
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", action)
    tree = factory.create_tree_from_text(wrap_main("<Act/>"))
    async with tree:
        assert await tree.tick_exactly_once() is RUNNING
        for _ in range(checkpoints):
            await anyio.lowlevel.checkpoint()
        await tree.halt_tree()
        assert tree.root_node.status is NodeStatus.IDLE
    return events


def test_the_installed_anyio_has_what_lazy_scopes_need() -> None:
    """Not silently on the slower path: the internals the halt relies on are there."""
    assert _asyncio._anyio_internals() is not None


async def test_the_cancellation_is_level_triggered() -> None:
    """An action that catches the halt and awaits again is cancelled again."""
    events: list[str] = []

    async def stubborn(node: Any) -> bool:
        try:
            await anyio.sleep(10)
        except anyio.get_cancelled_exc_class():
            events.append("caught")
            try:
                await anyio.sleep(10)
            except anyio.get_cancelled_exc_class():
                events.append("caught again")
                raise
        return True

    assert await halted(stubborn, events) == ["caught", "caught again"]


async def test_an_inner_scope_passes_the_halt_on() -> None:
    """A halt that arrives inside the action's own (unshielded) scope goes through it: the
    scope does not swallow it, the code after the scope never runs."""
    events: list[str] = []

    async def nested(node: Any) -> bool:
        with anyio.move_on_after(100) as scope:
            await anyio.sleep(10)
        events.append(f"after the scope, caught={scope.cancelled_caught}")
        return True

    assert await halted(nested, events) == []


async def test_a_scope_entered_after_the_halt_is_cancelled_too() -> None:
    events: list[str] = []

    async def cleanup(node: Any) -> bool:
        try:
            await anyio.sleep(10)
        finally:
            with anyio.move_on_after(100) as scope:
                try:
                    await anyio.sleep(1)
                except anyio.get_cancelled_exc_class():
                    events.append("inner sleep cancelled")
                    raise
            events.append(f"after the inner scope, caught={scope.cancelled_caught}")
        return True

    # The inner scope is inside the cancelled one: its sleep is cancelled, and the
    # cancellation is the halt's, which the inner scope lets through.
    assert await halted(cleanup, events) == ["inner sleep cancelled"]


@pytest.mark.parametrize("checkpoints", [0, 1, 3])
async def test_a_shield_holds_the_halt_back_until_it_closes(checkpoints: int) -> None:
    events: list[str] = []

    async def shielded(node: Any) -> bool:
        with anyio.CancelScope(shield=True):
            for step in range(3):
                await anyio.sleep(1)
                events.append(f"shielded {step}")
        events.append("after the shield")  # runs: no await between
        try:
            await anyio.lowlevel.checkpoint()
        except anyio.get_cancelled_exc_class():
            events.append("cancelled at the next await")
            raise
        return True

    assert await halted(shielded, events, checkpoints=checkpoints) == [
        "shielded 0",
        "shielded 1",
        "shielded 2",
        "after the shield",
        "cancelled at the next await",
    ]


async def test_a_nested_shield_inside_a_scope_of_the_action() -> None:
    """Scopes the action entered before the halt, a shield among them: the halt is held
    back by the shield, then goes through the outer scope."""
    events: list[str] = []

    async def layered(node: Any) -> bool:
        with anyio.CancelScope():
            with anyio.CancelScope(shield=True):
                await anyio.sleep(1)
                events.append("shielded part done")
            await anyio.sleep(10)
            events.append("never")
        events.append("never either")
        return True

    assert await halted(layered, events) == ["shielded part done"]


async def test_a_value_returned_after_catching_the_halt_is_dropped() -> None:
    """The halted node is IDLE (``halted`` checks) whatever the coroutine returned."""
    events: list[str] = []

    async def returns(node: Any) -> bool:
        try:
            await anyio.sleep(10)
        except anyio.get_cancelled_exc_class():
            events.append("returns False")
            return False
        return True

    assert await halted(returns, events) == ["returns False"]


#: What the tree raises for an action whose task was cancelled by something else than it.
CANCELLED_ELSEWHERE = (
    "Exception in node 'Act::3' [Act]: the action's task was cancelled, and not by the tree "
    "(task.cancel() on it, or a CancelledError it raised or let through from a future "
    "cancelled elsewhere): it has no result (an action that gives up returns False)"
)


async def _run_beside_a_sleeper(action: Action) -> tuple[BaseException, dict[str, object]]:
    """``action`` as ``Act`` in a Parallel beside a long coroutine action: what
    ``tree.run()`` raised (within a bound: a hang fails the test), and the blackboard."""
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", action)

    async def sleeper(node: Any) -> bool:
        await anyio.sleep(60)
        return True

    factory.register_simple_action("Sleeper", sleeper)
    tree = factory.create_tree_from_text(
        wrap_main('<Parallel><Sleeper _onHalted="sleeper_halted := true"/><Act/></Parallel>')
    )
    with anyio.fail_after(30), pytest.raises(aiobt.NodeExecutionError) as raised:
        await tree.run()
    assert tree.root_node.status is NodeStatus.IDLE
    return raised.value, tree.root_blackboard().snapshot()


def _native_only(backend: Any) -> None:
    if backend[0] != "asyncio":
        pytest.skip("asyncio's native cancellation: trio cancels only through scopes")


async def test_an_action_cancelling_its_own_task_is_an_error_not_a_hang(
    anyio_backend: Any,
) -> None:
    """``task.cancel()`` on an action's task, by the action itself: the node has no result,
    so the tree raises (with the node's path) and halts the rest, instead of waiting on a
    RUNNING node for ever."""
    _native_only(anyio_backend)
    import asyncio

    async def cancels_itself(node: Any) -> bool:
        await anyio.sleep(0.01)
        task = asyncio.current_task()
        assert task is not None
        task.cancel()
        await anyio.sleep(1)
        return True

    error, board = await _run_beside_a_sleeper(cancels_itself)
    assert str(error) == CANCELLED_ELSEWHERE
    assert isinstance(error.__cause__, aiobt.ActionCancelledError)
    assert board == {"sleeper_halted": True}


async def test_a_cancelled_future_let_through_is_an_error(anyio_backend: Any) -> None:
    """An action awaiting a future that another task cancels gets ``CancelledError`` and
    lets it through: the same error, raised as soon as the task ended."""
    _native_only(anyio_backend)
    import asyncio

    async def awaits_a_future(node: Any) -> bool:
        future = asyncio.get_running_loop().create_future()
        asyncio.get_running_loop().call_later(0.01, future.cancel)
        await future
        return True

    error, board = await _run_beside_a_sleeper(awaits_a_future)
    assert str(error) == CANCELLED_ELSEWHERE
    assert board == {"sleeper_halted": True}


async def test_a_cancellation_raised_in_the_first_step_is_an_error(anyio_backend: Any) -> None:
    """Raised before the action ever suspends: the tick that started it raises."""
    _native_only(anyio_backend)
    import asyncio

    async def raises_at_once(node: Any) -> bool:
        raise asyncio.CancelledError

    error, board = await _run_beside_a_sleeper(raises_at_once)
    assert str(error) == CANCELLED_ELSEWHERE
    assert board == {"sleeper_halted": True}


async def test_the_callers_cancellation_is_still_a_cancellation(anyio_backend: Any) -> None:
    """The actions cancelled with the tree (the caller's scope) are not that error: the
    tree halts everything and the caller's scope catches its cancellation, on trio too,
    where the actions' tasks see the caller's cancellation themselves."""
    events: list[str] = []

    async def sleeps(node: Any) -> bool:
        try:
            await anyio.sleep(60)
        finally:
            events.append("cleaned up")
        return True

    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", sleeps)
    tree = factory.create_tree_from_text(wrap_main("<Parallel><Act/><Act/></Parallel>"))
    with anyio.move_on_after(1) as scope:
        await tree.run()
    assert scope.cancelled_caught
    assert events == ["cleaned up", "cleaned up"]
    assert tree.root_node.status is NodeStatus.IDLE
