"""Tree: the async shell around the synchronous tick (BT.CPP include/behaviortree_cpp/bt_factory.h
``Tree``): the scope that owns every task, the tick loops, halting and cancellation."""

from __future__ import annotations

__all__ = ("MAX_RETICKS", "SubtreeInfo", "Tree")

import asyncio
import enum
import math
import threading
from collections.abc import Callable, Coroutine, Iterator, Mapping
from dataclasses import dataclass, field
from types import TracebackType
from typing import TYPE_CHECKING

import anyio
import anyio.lowlevel

from ._context import TreeContext, check_halt_timeout
from ._tasks import ActionRun
from .errors import BlackboardError, HaltTimeoutError, TreeStateError
from .observers.stream import ChangeStream
from .status import NodeStatus
from .tree_run import TreeRun

if TYPE_CHECKING:
    from ._registry import NodeRegistration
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


def _late_tasks_error(late: list[ActionRun], halt_timeout: float) -> HaltTimeoutError:
    def fate(run: ActionRun) -> str:
        if run.abandoned:
            return "its coroutine was closed: it kept ignoring its cancellation"
        return "waited for until it ended"

    return HaltTimeoutError(
        f"{len(late)} action task(s) did not end within the halt timeout of {halt_timeout:g} s "
        "when the tree's scope closed: "
        + "; ".join(f"node '{run.node.full_path}', task {run.name!r} ({fate(run)})" for run in late)
    )


class _HaltRequest:
    """A halt_tree() from another task, answered by the driving task."""

    __slots__ = ("done", "error")

    def __init__(self) -> None:
        self.done = anyio.Event()
        self.error: Exception | None = None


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

    def __init__(
        self,
        root: TreeNode,
        context: TreeContext,
        subtrees: list[SubtreeInfo],
        *,
        uses_runner: bool | None = None,
        registrations: Mapping[str, NodeRegistration] | None = None,
    ) -> None:
        """A tree of ``root``; ``uses_runner``: whether a node needs the runner, when known
        (a tree plan knows it), else found from the nodes' classes; ``registrations``: the
        factory's registrations when it was created (BT.CPP ``Tree::manifests``: the node
        models written with it)."""
        self._registrations: Mapping[str, NodeRegistration] = (
            registrations if registrations is not None else {}
        )
        self.root_node = root
        self.subtrees = subtrees
        self._context = context
        self._group_cm: anyio.abc.TaskGroup | None = None
        #: The thread whose event loop opened the scope: a tree runs on one loop.
        self._thread: int | None = None
        #: The task ticking the tree now (run(), tick_*()): one at a time.
        self._driver = False
        #: halt_tree() calls from other tasks, waiting for the driving task to halt.
        self._halt_requests: list[_HaltRequest] = []
        self._status = IDLE
        self._last_result: NodeStatus | None = None
        if uses_runner is None:
            uses_runner = any(
                getattr(type(node), "_needs_runner", False)
                for info in subtrees
                for node in info.nodes
            ) or getattr(type(root), "_needs_runner", False)
        context.uses_runner = uses_runner

    # -- scope --------------------------------------------------------------------------------
    async def __aenter__(self) -> Tree:
        if self._group_cm is not None:
            raise TreeStateError("this tree's scope is already open (nested `async with tree`)")
        group = anyio.create_task_group()
        await group.__aenter__()
        self._group_cm = group
        self._thread = threading.get_ident()
        self._context.open(group, _running_asyncio_loop())
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> bool | None:
        group = self._group_cm
        assert group is not None
        context = self._context
        halt_error: BaseException | None = None
        try:
            with anyio.CancelScope(shield=True):
                await self._halt_everything()
        except Exception as error:  # reported after the scope is closed, unless one is flying
            halt_error = error
        finally:
            # Nothing outlives the scope: tasks still finishing a cleanup (a halt that timed
            # out) are waited for; those that ignore their cancellation beyond the halt
            # timeout have their coroutine closed (docs/design.md, "Halt timeout").
            tasks = context.tasks
            late = []
            if tasks is not None:
                with anyio.CancelScope(shield=True):
                    late = await tasks.close(context.halt_timeout)
            if late and halt_error is None:
                halt_error = _late_tasks_error(late, context.halt_timeout)
            group.cancel_scope.cancel()  # the timer task
            context.close()
            self._group_cm = None
            self._thread = None
            if exc is not None and not isinstance(exc, anyio.get_cancelled_exc_class()):
                # Our tasks never raise, so the group has nothing to add: let the user's
                # exception leave `async with tree:` as it is, not inside an ExceptionGroup.
                await group.__aexit__(None, None, None)
            else:
                await group.__aexit__(exc_type, exc, tb)
        held = context.held_cancel
        context.held_cancel = None
        if exc is None:
            if held is not None:
                raise held
            if halt_error is not None:
                raise halt_error
        return None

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
        if self._thread != threading.get_ident():
            raise TreeStateError(
                f"{what}() called from another thread than the one whose event loop opened "
                "the tree's scope: a tree runs on one event loop"
            )

    @property
    def status(self) -> NodeStatus:
        """What the root returned at the last tick (kept after the root resets to IDLE);
        IDLE before the first tick and after a halt."""
        return self._status

    @property
    def last_result(self) -> NodeStatus | None:
        """The status that ended the last run (SUCCESS, FAILURE or SKIPPED), or None."""
        return self._last_result

    async def start(self, task_group: anyio.abc.TaskGroup, sleep: float | None = None) -> TreeRun:
        """Run the tree (``run(sleep)``) as a task of ``task_group``; return its handle once
        it has started. See ``TreeRun``: ``await handle.wait()``, ``handle.cancel()``."""
        handle = TreeRun(self)
        result: TreeRun = await task_group.start(handle._run, sleep)
        return result

    def changes(self, max_buffer: int = 10_000) -> ChangeStream:
        """The status changes of every node from now on, as an async stream (bounded: the
        oldest changes a slow reader has not read are dropped and counted; see
        ``ChangeStream``)."""
        return ChangeStream(self, max_buffer)

    # -- ticking ------------------------------------------------------------------------------
    def tick_exactly_once(self) -> Coroutine[None, None, NodeStatus]:
        """Tick the root once; never re-tick, even when a node asked for it.

        A coroutine function: ``await tree.tick_exactly_once()`` (written as a plain
        function returning the coroutine of ``_tick``, one coroutine per tick instead of
        two: this is the fixed cost of every tick)."""
        return self._tick(_Mode.EXACTLY_ONCE, "tick_exactly_once")

    def tick_once(self) -> Coroutine[None, None, NodeStatus]:
        """Tick the root, and again at once while it is RUNNING and a wake-up is pending
        (one asked for before or during the tick, as BT.CPP's ``tickOnce``).

        A coroutine function: ``await tree.tick_once()`` (see ``tick_exactly_once``)."""
        return self._tick(_Mode.ONCE, "tick_once")

    async def _tick(self, mode: _Mode, what: str) -> NodeStatus:
        """``tick_once()`` and ``tick_exactly_once()``: ``_tick_root()``, with the common case
        done here in one coroutine, without its frames. That case is a tree without coroutine
        actions (no runner), with nothing to settle and no error kept: its tick never waits.
        The steps are ``_drive()``'s, in the same order."""
        if self._group_cm is None or self._thread != threading.get_ident():
            self._require_scope(what)
        context = self._context
        if (
            self._driver
            or context.uses_runner
            or context._unsettled
            or context.background_error is not None
        ):
            return await self._tick_root(mode, 0.0)
        self._driver = True
        try:
            while True:
                # _tick_now(), inlined.
                context.outside_write = False
                context.ticking = True
                try:
                    status = self.root_node.execute_tick()
                finally:
                    context.ticking = False
                if self._halt_requests:
                    return await self._halt_on_request()
                if status is RUNNING and mode is _Mode.ONCE and context.wake_flag:
                    status = await self._reticks(status, in_runner=False)
                    if self._halt_requests:
                        return await self._halt_on_request()
                if self._end_tick(status):
                    return status
        except BaseException:
            await self._halt_after_error()
            raise
        finally:
            self._driver = False
            if self._halt_requests:
                self._answer_halt_requests(None)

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
        if sleep is not None and math.isnan(sleep):
            raise ValueError("sleep must be a number of seconds or None (got nan)")
        if self._driver:
            raise TreeStateError(
                "this tree is already being ticked (run(), tick_*()) by another task, or by "
                "an action of its own awaiting it, which would deadlock: a tree is driven by "
                "one task at a time; to stop a running tree, halt_tree() or cancel its task"
            )
        # Invariant: True while one task runs this loop. The tick's own code cannot await
        # halt_tree() in the driving task (it is synchronous), so no task identity is needed.
        self._driver = True
        try:
            return await self._drive(mode, sleep)
        finally:
            self._driver = False
            if self._halt_requests:
                self._answer_halt_requests(None)

    async def _drive(self, mode: _Mode, sleep: float | None) -> NodeStatus:
        context = self._context
        root = self.root_node
        in_runner = context.uses_runner
        status = IDLE
        try:
            if context._unsettled:
                await context.settle()
            if context.background_error is not None:
                context.raise_background_error()
            while True:
                status = await self._tick_in_runner() if in_runner else self._tick_now()
                if self._halt_requests:
                    return await self._halt_on_request()
                if mode is not _Mode.EXACTLY_ONCE and status is RUNNING and context.wake_flag:
                    status = await self._reticks(status, in_runner)
                    if self._halt_requests:
                        return await self._halt_on_request()
                if not self._end_tick(status):
                    continue
                if mode is not _Mode.WHILE_RUNNING or status is not RUNNING:
                    return status
                if root._quiet:
                    # Everything running waits on a task or a timer, which will wake the
                    # tree: no polling, no CPU.
                    await context.wait_wake_up(None)
                elif sleep is not None and sleep <= 0:
                    context.wake_flag = context.outside_write = False
                    await anyio.lowlevel.checkpoint()
                else:
                    await context.wait_wake_up(
                        None if sleep is None or math.isinf(sleep) else sleep
                    )
                # A wake-up and the caller's cancellation can come in the same loop step;
                # the cancellation wins: no new tick (which could start a new action) after it.
                await anyio.lowlevel.checkpoint_if_cancelled()
                if self._halt_requests:
                    return await self._halt_on_request()
                if context.unsettled:
                    await context.settle()
        except BaseException:
            await self._halt_after_error()
            raise

    async def _reticks(self, status: NodeStatus, in_runner: bool) -> NodeStatus:
        """Tick again at once while the root is RUNNING and a wake-up is pending (at most
        ``MAX_RETICKS`` times, yielding to the loop every ``_RETICKS_PER_CHECKPOINT``); stop
        early when a halt_tree() is waiting, which the caller answers."""
        context = self._context
        reticks = 0
        while status is RUNNING and context.wake_flag and reticks < MAX_RETICKS:
            context.wake_flag = False
            reticks += 1
            if reticks % _RETICKS_PER_CHECKPOINT == 0:
                await anyio.lowlevel.checkpoint()
            status = await self._tick_in_runner() if in_runner else self._tick_now()
            if self._halt_requests:
                break
        return status

    def _end_tick(self, status: NodeStatus) -> bool:
        """Keep what the root returned (a completed root goes back to IDLE) and raise an error
        kept from outside the tick; False when the root returned IDLE (tick again)."""
        self._status = status
        if status is SUCCESS or status is FAILURE:
            self.root_node.reset_status()
            self._last_result = status
        elif status is NodeStatus.SKIPPED:
            self._last_result = status
        if status is IDLE:
            return False
        if self._context.background_error is not None:
            self._context.raise_background_error()
        return True

    async def _halt_after_error(self) -> None:
        """The tree is halted before any error or cancellation leaves it: every RUNNING node
        is halted, its task's cleanup awaited and its _onHalted run (docs/differences.md)."""
        with anyio.CancelScope(shield=True):
            await self._halt_everything(suppress=True)
        self._context.held_cancel = None  # the exception in flight is what leaves

    def _tick_now(self) -> NodeStatus:
        """A tick of a tree without coroutine actions: nothing in it ever waits."""
        context = self._context
        context.outside_write = False  # this tick reads what was written before it
        context.ticking = True
        try:
            return self.root_node.execute_tick()
        finally:
            context.ticking = False

    async def _tick_in_runner(self) -> NodeStatus:
        """A tick that may wait (a halted task's cleanup, an action's first step)."""
        return await self._context.run_exclusive(self._tick_now)

    # -- halting ------------------------------------------------------------------------------
    async def halt_tree(self) -> None:
        """Halt every RUNNING node (awaiting their tasks' cleanup), reset the tree to IDLE.

        From another task while one runs the tree (``run()``, ``tick_*()``): the running task
        halts the tree at its next step (after the tick in progress) and returns IDLE; this
        call returns once the halt is done, raising its error if it had one.

        Differs from BT.CPP: ``_onHalted`` runs once, only on nodes that were RUNNING.
        """
        self._require_scope("halt_tree")
        context = self._context
        if self._driver:
            request = _HaltRequest()
            self._halt_requests.append(request)
            context.emit_wake_up()
            await request.done.wait()
            if request.error is not None:
                raise request.error
            return
        with anyio.CancelScope(shield=True):
            await self._halt_everything()
        held = context.held_cancel
        if held is not None:
            context.held_cancel = None
            raise held

    async def replace(self, new_tree: Tree) -> list[str]:
        """Hot reload: halt this tree, carry its blackboard over to ``new_tree``; then run
        ``new_tree`` instead (``aiobt run --reload`` does this when the file changes).

        The halt is ``halt_tree()``'s: every RUNNING node is halted, its cleanup and
        ``_onHalted`` done, and a ``run()`` in another task returns IDLE. The values of the
        main tree's blackboard are set on ``new_tree``'s root blackboard, each through
        ``set`` (so the new tree's types apply).

        Limits: only the main tree's own entries are carried (a SubTree's local entries are
        not, nor a parent blackboard the tree was created with, which both share anyway);
        the new tree starts from IDLE, so running actions start again and node state
        (Repeat's count, RunOnce, a Timeout's deadline) begins afresh.

        Returns:
            The keys whose value the new tree refused (a type it declares otherwise).
        """
        if new_tree is self:
            raise ValueError("replace() needs another tree: this one is the one replaced")
        if self.in_scope or self._driver:
            await self.halt_tree()
        target = new_tree.root_blackboard()
        refused: list[str] = []
        for key, value in self.root_blackboard().snapshot().items():
            try:
                target.set(key, value)
            except BlackboardError:  # noqa: PERF203 - each key on its own
                refused.append(key)
        return refused

    async def _halt_on_request(self) -> NodeStatus:
        """In the driving task: halt_tree() was called from another task."""
        error: Exception | None = None
        try:
            with anyio.CancelScope(shield=True):
                await self._halt_everything()
        except Exception as exc:
            error = exc
        self._status = IDLE
        self._answer_halt_requests(error)
        return IDLE

    def _answer_halt_requests(self, error: Exception | None) -> None:
        requests, self._halt_requests = self._halt_requests, []
        for request in requests:
            request.error = error
            request.done.set()

    async def _halt_everything(self, *, suppress: bool = False) -> None:
        context = self._context
        error: Exception | None = None
        try:
            if context.unsettled:
                await context.settle()
        except Exception as exc:
            error = exc
        try:
            if context.uses_runner:
                await context.run_exclusive(self._halt_all)
            else:
                self._halt_all()
        except Exception as exc:
            error = error or exc
        if error is not None and not suppress:
            raise error

    def _halt_all(self) -> None:
        """One halt of the whole tree: the root, then whatever its halt did not reach (a node
        left RUNNING or completed under an idle parent). The builder's per-subtree lists are
        in pre-order, parents before children, and much cheaper to walk than the tree."""
        context = self._context
        context.hold_halts()
        try:
            root = self.root_node
            if root.status is RUNNING:
                root.halt_node()
            for info in self.subtrees:
                for node in info.nodes:
                    status = node.status
                    if status is RUNNING:
                        node.halt_node()
                    elif status is not IDLE:
                        node.reset_status()
            root.reset_status()
        finally:
            context.release_halts()
            if self._status is RUNNING:  # a halted run; a finished one keeps its status
                self._status = IDLE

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
        self._context.halt_timeout = check_halt_timeout(seconds)

    def __repr__(self) -> str:
        return f"<Tree {self.subtrees[0].tree_id!r} root={self.root_node!r}>"
