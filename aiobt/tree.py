"""Tree: the async shell around the synchronous tick (BT.CPP include/behaviortree_cpp/bt_factory.h
``Tree``): the scope that owns every task, the tick loops, halting and cancellation."""

from __future__ import annotations

__all__ = ("MAX_RETICKS", "SubtreeInfo", "Tree")

import asyncio
import enum
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from types import TracebackType
from typing import TYPE_CHECKING

import anyio
import anyio.lowlevel

from ._context import TreeContext
from .errors import HaltTimeoutError, TreeStateError
from .status import NodeStatus

if TYPE_CHECKING:
    from .blackboard import Blackboard
    from .nodes.tree_node import TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

#: Re-ticks in a row (wake-ups inside ``tick_once``) between two yields to the event loop,
#: so that a tree that keeps asking for more ticks can still be cancelled.
_RETICKS_PER_CHECKPOINT = 64
#: At most this many re-ticks in one ``tick_once()``: a tree that asks for another tick on
#: every tick (``Repeat num_cycles="-1"`` over a synchronous child) returns RUNNING instead
#: of never returning (BT.CPP's tickOnce spins forever). The wake-up stays asked for, so the
#: next call, or tick_while_running, goes on at once.
MAX_RETICKS = 10_000


def _running_asyncio_loop() -> asyncio.AbstractEventLoop | None:
    """The asyncio loop when this code runs in an asyncio task (not under trio)."""
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return None
    return loop if asyncio.current_task() is not None else None


class _Mode(enum.Enum):
    EXACTLY_ONCE = 0
    ONCE = 1
    WHILE_RUNNING = 2


@dataclass
class SubtreeInfo:
    """One instantiated ``<BehaviorTree>``: the main tree first, then each SubTree instance."""

    tree_id: str
    instance_name: str
    blackboard: Blackboard
    nodes: list[TreeNode] = field(default_factory=list)


class Tree:
    """A tree created by ``BehaviorTreeFactory``.

    ``async with tree:`` opens the scope that owns every task the tree starts; leaving it
    halts what still runs (awaiting the cleanup and ``_onHalted`` of each RUNNING node).
    ``tick_while_running()`` and ``run()`` open that scope themselves when needed.
    """

    def __init__(self, root: TreeNode, context: TreeContext, subtrees: list[SubtreeInfo]) -> None:
        self.root_node = root
        self.subtrees = subtrees
        self._context = context
        self._group_cm: anyio.abc.TaskGroup | None = None
        self._scope_depth = 0

    # -- scope --------------------------------------------------------------------------------
    async def __aenter__(self) -> Tree:
        if self._group_cm is not None:
            raise TreeStateError("this tree's scope is already open (nested `async with tree`)")
        group = anyio.create_task_group()
        await group.__aenter__()
        self._group_cm = group
        self._context.task_group = group
        self._context.loop = _running_asyncio_loop()
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> bool | None:
        group = self._group_cm
        assert group is not None
        halt_error: BaseException | None = None
        try:
            with anyio.CancelScope(shield=True):
                await self._halt_everything()
        except Exception as error:  # reported after the scope is closed, unless one is flying
            halt_error = error
        finally:
            # Whatever is left (the timer task, tasks of nodes already reaped) ends here.
            abandoned = await self._reap_native_tasks()
            if abandoned and halt_error is None:
                # Nothing is lost silently: say which tasks outlive the tree.
                halt_error = HaltTimeoutError(
                    f"{len(abandoned)} action task(s) ignored their cancellation and are "
                    f"abandoned by the tree: {', '.join(abandoned)}"
                )
            self._context.loop = None
            group.cancel_scope.cancel()
            self._context.task_group = None
            self._context.timers.reset()
            self._group_cm = None
            try:
                if exc is not None and not isinstance(exc, anyio.get_cancelled_exc_class()):
                    # Our tasks never raise, so the group has nothing to add: let the user's
                    # exception leave `async with tree:` as it is, not inside an ExceptionGroup.
                    await group.__aexit__(None, None, None)
                else:
                    await group.__aexit__(exc_type, exc, tb)
            finally:
                self._context.task_group = None
        if halt_error is not None and exc is None:
            raise halt_error
        return None

    async def _reap_native_tasks(self) -> list[str]:
        """Cancel and await asyncio tasks still alive (none, unless a halt timed out); return
        the names of those that refused to end within the halt timeout."""
        tasks = self._context.native_tasks
        if not tasks:
            return []
        with anyio.CancelScope(shield=True):
            for task in list(tasks):
                task.cancel()
            with anyio.move_on_after(self._context.halt_timeout):
                await asyncio.wait(list(tasks))
        return [task.get_name() for task in tasks if not task.done()]

    @property
    def in_scope(self) -> bool:
        """True inside ``async with tree``."""
        return self._group_cm is not None

    def _require_scope(self, what: str) -> None:
        if self._group_cm is None:
            raise TreeStateError(
                f"{what}() must be called inside the tree's scope: `async with tree: "
                f"await tree.{what}()` (tick_while_running() and run() open it themselves)"
            )

    # -- ticking ------------------------------------------------------------------------------
    async def tick_exactly_once(self) -> NodeStatus:
        """Tick the root once; never re-tick, even when a node asked for it."""
        self._require_scope("tick_exactly_once")
        return await self._tick_root(_Mode.EXACTLY_ONCE, 0.0)

    async def tick_once(self) -> NodeStatus:
        """Tick the root, and again at once while it is RUNNING and a node asked for it."""
        self._require_scope("tick_once")
        return await self._tick_root(_Mode.ONCE, 0.0)

    async def tick_while_running(self, sleep: float | None = 0.01) -> NodeStatus:
        """Tick until the root returns SUCCESS, FAILURE or SKIPPED.

        Between ticks it waits for a wake-up (a task finished, a timer fired, a blackboard
        written from outside, a node asked for it) or at most ``sleep`` seconds, the polling
        period that stateful and reactive nodes need; ``sleep=None`` waits for wake-ups only.
        When everything RUNNING waits on a task or a timer, it waits for wake-ups only anyway,
        whatever ``sleep`` says: a tree waiting on its tasks uses no CPU.
        """
        if self._group_cm is None:
            async with self:
                return await self._tick_root(_Mode.WHILE_RUNNING, sleep)
        return await self._tick_root(_Mode.WHILE_RUNNING, sleep)

    async def run(self, sleep: float | None = None) -> NodeStatus:
        """Run the tree to completion, event-driven: ``tick_while_running(sleep)``.

        A finished task, a fired timer or a blackboard write from outside ticks the tree at
        once; nothing is polled. Trees with polled nodes (a ``StatefulActionNode`` that
        returns RUNNING, a condition reading state outside the blackboard) pass a polling
        period: ``run(sleep=0.01)``; even then, nothing is polled while everything RUNNING
        waits on a task or a timer.
        """
        return await self.tick_while_running(sleep)

    async def _tick_root(self, mode: _Mode, sleep: float | None) -> NodeStatus:
        context = self._context
        root = self.root_node
        status = IDLE
        try:
            if context.pending or context.settling:
                await context.settle()
            context.raise_background_error()
            while True:
                status = self._tick_root_once()
                if context.pending or context.settling:
                    await context.settle()
                if mode is not _Mode.EXACTLY_ONCE:
                    reticks = 0
                    while status is RUNNING and context.wake_flag and reticks < MAX_RETICKS:
                        reticks += 1
                        if reticks % _RETICKS_PER_CHECKPOINT == 0:
                            await anyio.lowlevel.checkpoint()
                        else:
                            # A settle above was shielded: a cancellation that came meanwhile
                            # must stop us before the next tick starts anything new.
                            await anyio.lowlevel.checkpoint_if_cancelled()
                        status = self._tick_root_once()
                        if context.pending or context.settling:
                            await context.settle()
                if status is SUCCESS or status is FAILURE:
                    root.reset_status()
                if status is IDLE:
                    continue
                context.raise_background_error()
                if mode is not _Mode.WHILE_RUNNING or status is not RUNNING:
                    return status
                if root._quiet:
                    # Everything running waits on a task or a timer, which will wake the
                    # tree: no polling, no CPU.
                    await context.wait_wake_up(None)
                elif sleep is not None and sleep <= 0:
                    context.wake_flag = False
                    await anyio.lowlevel.checkpoint()
                else:
                    await context.wait_wake_up(
                        None if sleep is None or math.isinf(sleep) else sleep
                    )
                # A wake-up and the caller's cancellation can come in the same loop step;
                # the cancellation wins: no new tick (which could start a new action) after it.
                await anyio.lowlevel.checkpoint_if_cancelled()
                if context.pending or context.settling:
                    await context.settle()
        except BaseException:
            # The tree is halted before any error or cancellation leaves it: every RUNNING
            # node is halted, its task reaped and its _onHalted run (docs/differences.md).
            with anyio.CancelScope(shield=True):
                await self._halt_everything(suppress=True)
            raise

    def _tick_root_once(self) -> NodeStatus:
        context = self._context
        # This tick serves every wake-up asked for before it; only those asked for during
        # or after it make tick_once() tick again.
        context.wake_flag = False
        context.ticking = True
        try:
            return self.root_node.execute_tick()
        finally:
            context.ticking = False

    # -- halting ------------------------------------------------------------------------------
    async def halt_tree(self) -> None:
        """Halt every RUNNING node (awaiting their tasks' cleanup), reset the tree to IDLE.

        Differs from BT.CPP: ``_onHalted`` runs once, only on nodes that were RUNNING.
        """
        self._require_scope("halt_tree")
        with anyio.CancelScope(shield=True):
            await self._halt_everything()

    async def _halt_everything(self, *, suppress: bool = False) -> None:
        context = self._context
        try:
            root = self.root_node
            if root.status is RUNNING:
                root.halt_node()
            # Whatever the root's halt did not reach (a node left RUNNING or completed under
            # an idle parent). The builder's per-subtree lists are in pre-order: parents
            # before children, and much cheaper to walk than the tree itself.
            for info in self.subtrees:
                for node in info.nodes:
                    status = node.status
                    if status is RUNNING:
                        node.halt_node()
                    elif status is not IDLE:
                        node.reset_status()
            root.reset_status()
        except Exception:
            if not suppress:
                await context.settle()
                raise
        try:
            await context.settle()
        except Exception:
            if not suppress:
                raise

    # -- accessors ----------------------------------------------------------------------------
    def root_blackboard(self) -> Blackboard:
        """The main tree's blackboard."""
        return self.subtrees[0].blackboard

    def iter_nodes(self) -> Iterator[TreeNode]:
        """Every node, depth-first pre-order (iterative: deep trees are fine)."""
        stack = [self.root_node]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(list(node.iter_children())))

    def apply_visitor(self, visitor: Callable[[TreeNode], object]) -> None:
        """Call ``visitor(node)`` for every node, depth-first pre-order."""
        for node in self.iter_nodes():
            visitor(node)

    def emit_wake_up(self) -> None:
        """Wake ``tick_while_running`` now, e.g. after changing the blackboard from outside."""
        self._context.emit_wake_up()

    @property
    def halt_timeout(self) -> float:
        """Seconds a halted task gets to finish its cleanup before ``HaltTimeoutError``."""
        return self._context.halt_timeout

    @halt_timeout.setter
    def halt_timeout(self, seconds: float) -> None:
        self._context.halt_timeout = seconds

    def __repr__(self) -> str:
        return f"<Tree {self.subtrees[0].tree_id!r} root={self.root_node!r}>"
