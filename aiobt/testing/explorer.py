"""The cancellation explorer: cancel a scenario at every point it can be interrupted.

A user's request that drives a tree can be cancelled at any moment the request waits. The
explorer runs a scenario once to find those moments, then once more per moment, cancelling
there from outside (like a caller whose ``move_on_after`` expired), and checks after each run:

* every node that was RUNNING was halted exactly once: no node is left RUNNING, none went
  from RUNNING to IDLE without a halt, and its ``on_halted``/``_onHalted`` ran once per halt;
* the cleanup of a halted coroutine action finished before the ``_onHalted`` of the node and
  of its ancestors ran, and before any node was ticked again (a halt inside a tick waits for
  it; only a task the tree gave up on, past its halt timeout, may still be running);
* no task is left: every action coroutine ended, the tree's scope is closed, and no task
  started during the run is still alive (asyncio: ``asyncio.all_tasks()``; trio: the task
  tree);
* the cancellation reached the caller: the scenario raised the backend's cancellation
  exception, or it returned during its final shielded halts with the cancellation still
  pending (the caller's next checkpoint raises it); raising anything else is a violation.

``forbid_late_starts=True`` adds a stricter one: nothing starts (no node IDLE->RUNNING, no
action coroutine) once the cancellation was requested.

The interruption points are:

* ``after tick N``: the first moment the scenario waits after the N-th tick of the root;
* ``await K of 'PATH'``: the K-th time the coroutine of the action at ``PATH`` suspends
  (counted over all its runs), while it suspends, from the action's own task.

The first run (without cancellation) is checked too. Run the explorer under virtual time
(``aiobt.testing.run_virtual`` or the ``virtual_clock`` pytest fixtures): every run is then
deterministic and takes no real time::

    report = await explore_cancellation(make_tree, lambda tree: tree.tick_while_running())
    assert report.cancelled == len(report.points)

It instruments each fresh tree through instance attributes (its nodes' ``execute_tick``,
``halt_node``, ``on_halted``, the action coroutines): the classes are untouched.
"""

from __future__ import annotations

__all__ = (
    "CancellationReport",
    "CancellationViolation",
    "InterruptionPoint",
    "PointResult",
    "explore_cancellation",
)

import asyncio
from collections.abc import Awaitable, Callable, Coroutine, Generator, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import anyio
import anyio.lowlevel

from ..nodes.coroutine import CoroActionNode, StatefulActionNode
from ..observers.base import StatusChangeLogger
from ..status import NodeStatus

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

RUNNING = NodeStatus.RUNNING
IDLE = NodeStatus.IDLE

TreeFactory = Callable[[], "Tree"]
Scenario = Callable[["Tree"], Awaitable[object]]

#: Lines of a run's trace kept in a report (the end of a longer trace is kept).
TRACE_LIMIT = 400

Outcome = Literal["cancelled", "returned", "raised", "finished first", "not reached"]


@dataclass(frozen=True)
class InterruptionPoint:
    """A moment a scenario can be cancelled at.

    Attributes:
        kind: ``"tick"`` (the first wait after a tick of the root) or ``"await"`` (an
            action's coroutine suspending).
        ordinal: the tick's number, or the number of that action's suspension (1-based,
            counted over all its runs).
        node: the action's ``full_path`` for ``"await"`` points.
    """

    kind: Literal["tick", "await"]
    ordinal: int
    node: str | None = None

    def __str__(self) -> str:
        if self.kind == "tick":
            return f"after tick {self.ordinal}"
        return f"await {self.ordinal} of '{self.node}'"


@dataclass
class PointResult:
    """One run of the scenario.

    Attributes:
        point: where it was cancelled (``None``: the first run, not cancelled).
        outcome: ``"cancelled"`` (the cancellation reached the caller), ``"returned"``,
            ``"raised"``, ``"finished first"`` (the scenario returned before it waited again
            after the point) or ``"not reached"`` (the run never got to the point).
        problems: the invariants the run broke (empty: none).
        trace: what happened, in order: ticks, transitions, halts, ``_onHalted`` scripts,
            the coroutines' awaits and ends, the cancellation (``**``).
        backend: ``"asyncio"`` or ``"trio"``.
    """

    point: InterruptionPoint | None
    outcome: Outcome
    problems: list[str] = field(default_factory=list)
    trace: list[str] = field(default_factory=list)
    backend: str = ""

    @property
    def ok(self) -> bool:
        """True when the run broke no invariant."""
        return not self.problems


def _format_trace(trace: list[str]) -> str:
    skipped = max(0, len(trace) - TRACE_LIMIT)
    lines = [f"    ... ({skipped} earlier lines left out)"] if skipped else []
    width = len(str(len(trace)))
    lines += [f"    {i:>{width}}  {line}" for i, line in enumerate(trace, 1) if i > skipped]
    return "\n".join(lines)


class CancellationViolation(AssertionError):
    """A run of the explorer broke an invariant; ``str()`` is the report.

    Attributes:
        result: the failing run (its point, problems and trace).
        index: the point's position among the points (1-based; 0 for the first run).
        total: how many points the scenario has.
    """

    def __init__(self, result: PointResult, index: int, total: int) -> None:
        self.result = result
        self.index = index
        self.total = total
        super().__init__(self._report())

    @property
    def point(self) -> InterruptionPoint | None:
        return self.result.point

    @property
    def problems(self) -> list[str]:
        return self.result.problems

    @property
    def trace(self) -> list[str]:
        return self.result.trace

    def _report(self) -> str:
        result = self.result
        if result.point is None:
            where = f"the run without cancellation ({result.backend})"
        else:
            where = (
                f"cancelling at point {self.index} of {self.total} ({result.point}, "
                f"{result.backend})"
            )
        count = len(result.problems)
        lines = [f"{where} broke {count} invariant{'s' if count != 1 else ''}:"]
        lines += [f"  - {problem}" for problem in result.problems]
        lines.append("trace of that run (** marks the cancellation):")
        lines.append(_format_trace(result.trace))
        return "\n".join(lines)

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.result, self.index, self.total))


@dataclass
class CancellationReport:
    """What ``explore_cancellation`` found.

    Attributes:
        reference: the first run, without cancellation.
        points: every interruption point of that run, in order.
        results: one run per point, in the same order.
    """

    reference: PointResult
    points: list[InterruptionPoint]
    results: list[PointResult]

    @property
    def violations(self) -> list[PointResult]:
        """The runs that broke an invariant (the first run included)."""
        return [r for r in (self.reference, *self.results) if r.problems]

    @property
    def cancelled(self) -> int:
        """How many runs ended with the cancellation reaching the caller."""
        return sum(r.outcome == "cancelled" for r in self.results)

    def outcomes(self) -> dict[str, int]:
        """How many runs ended in each way."""
        counts: dict[str, int] = {}
        for result in self.results:
            counts[result.outcome] = counts.get(result.outcome, 0) + 1
        return counts

    def __str__(self) -> str:
        outcomes = ", ".join(f"{n} {outcome}" for outcome, n in self.outcomes().items())
        return (
            f"{len(self.points)} interruption points ({outcomes or 'none'}), "
            f"{len(self.violations)} violating runs"
        )


# -- instrumentation ------------------------------------------------------------------------
class _NodeState:
    __slots__ = ("halting", "halts", "on_halted_calls", "on_halted_runs", "ticking")

    def __init__(self) -> None:
        #: Depth of calls of the node's execute_tick / halt_node in progress.
        self.ticking = 0
        self.halting = 0
        #: Halts of the node while it was RUNNING.
        self.halts = 0
        #: Runs of its ``_onHalted`` script; calls of its ``on_halted`` (stateful actions).
        self.on_halted_runs = 0
        self.on_halted_calls = 0


class _Tap:
    """Wraps one coroutine of an action: sees every suspension, cancellation and its end."""

    def __init__(self, probe: _Probe, node: TreeNode, coro: Coroutine[Any, Any, object]) -> None:
        self.probe = probe
        self.node = node
        self.coro = coro
        self.started = False
        self.ended = False
        #: The node was halted while this coroutine ran: its end is the end of the cleanup.
        self.halted = False
        #: The coroutine began once the cancellation had been requested.
        self.late = False
        #: The run the node made for this coroutine (its ``given_up`` says a halt timed out).
        self.run_state: Any = getattr(node, "_run", None)

    async def run(self) -> object:
        return await self

    def __await__(self) -> Generator[Any, Any, object]:
        probe = self.probe
        path = self.node.full_path
        coro = self.coro
        cancelled = anyio.get_cancelled_exc_class()
        self.started = True
        self.late = probe.cancel_requested
        probe.log(f"{path}: coroutine started")
        if probe.forbid_late_starts and probe.cancel_requested:
            probe.problem(
                f"the coroutine of '{path}' was started after the cancellation had been requested"
            )
        value: Any = None
        error: BaseException | None = None
        while True:
            try:
                if error is None:
                    yielded = coro.send(value)
                else:
                    thrown, error = error, None
                    yielded = coro.throw(thrown)
            except StopIteration as stop:
                self._end(f"returned {stop.value!r}")
                return stop.value
            except cancelled:
                self._end("ended by the cancellation")
                raise
            except BaseException as exc:
                self._end(f"raised {_describe(exc)}")
                raise
            probe.suspended(self)
            try:
                value = yield yielded
            except GeneratorExit:
                coro.close()
                self._end("closed")
                raise
            except BaseException as exc:
                if isinstance(exc, cancelled):
                    probe.log(f"{path}: cancellation delivered")
                error = exc
                value = None

    def _end(self, how: str) -> None:
        self.ended = True
        probe = self.probe
        suffix = " (its cleanup is done)" if self.halted else ""
        probe.log(f"{self.node.full_path}: coroutine {how}{suffix}")
        if probe.live.get(self.node) is self:
            del probe.live[self.node]


class _Logger(StatusChangeLogger):
    def __init__(self, tree: Tree, probe: _Probe) -> None:
        super().__init__(tree)
        self.probe = probe

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        self.probe.changed(node, prev_status, status)


class _Probe:
    """The instrumentation of one tree for one run."""

    def __init__(self, tree: Tree, target: InterruptionPoint | None) -> None:
        self.tree = tree
        self.target = target
        self.trace: list[str] = []
        self.points: list[InterruptionPoint] = []
        self.problems: list[str] = []
        self.reached = False
        #: Set when the cancellation was requested.
        self.cancel_requested = False
        #: Whether starting a node after that is a violation (``forbid_late_starts``).
        self.forbid_late_starts = False
        #: Called when the target point is reached: with True for an await point (cancel
        #: now, from the action's task), False for a tick point (cancel at the next wait).
        self.on_target: Callable[[bool], None] = lambda immediate: None
        self.ticks = 0
        self.await_counts: dict[str, int] = {}
        self.states: dict[TreeNode, _NodeState] = {}
        #: The coroutine of each coroutine action while it runs.
        self.live: dict[TreeNode, _Tap] = {}
        self.taps: list[_Tap] = []
        self._logger = _Logger(tree, self)
        self._install()

    def log(self, line: str) -> None:
        self.trace.append(line)

    def problem(self, text: str) -> None:
        if text not in self.problems:
            self.problems.append(text)
            self.log(f"!! {text}")

    def close(self) -> None:
        self._logger.close()

    # -- points -------------------------------------------------------------------------------
    def point(self, point: InterruptionPoint, immediate: bool) -> None:
        self.points.append(point)
        if point == self.target and not self.reached:
            self.reached = True
            self.on_target(immediate)

    def suspended(self, tap: _Tap) -> None:
        path = tap.node.full_path
        count = self.await_counts[path] = self.await_counts.get(path, 0) + 1
        self.log(f"{path}: await {count}")
        self.point(InterruptionPoint("await", count, path), immediate=True)

    # -- hooks --------------------------------------------------------------------------------
    def _install(self) -> None:
        root = self.tree.root_node
        for node in self.tree.iter_nodes():
            state = self.states[node] = _NodeState()
            _patch(node, "execute_tick", self._wrap_tick(node, state, node is root))
            _patch(node, "halt_node", self._wrap_halt(node, state))
            conditions = node._conditions
            if conditions is not None and conditions.on_halted is not None:
                _patch(node, "_run_on_halted", self._wrap_on_halted_script(node, state))
            if isinstance(node, StatefulActionNode):
                _patch(node, "on_halted", self._wrap_on_halted(node, state))
            if isinstance(node, CoroActionNode):
                _patch(node, "_coroutine", self._wrap_coroutine(node))

    def _wrap_tick(
        self, node: TreeNode, state: _NodeState, is_root: bool
    ) -> Callable[[], NodeStatus]:
        original = node.execute_tick

        def execute_tick() -> NodeStatus:
            self._check_no_cleanup_running(node)
            number = 0
            if is_root:
                self.ticks += 1
                number = self.ticks
                self.log(f"tick {number}:")
            state.ticking += 1
            try:
                status = original()
            except BaseException as exc:
                if is_root:
                    self.log(f"tick {number} raised {_describe(exc)}")
                raise
            finally:
                state.ticking -= 1
            if is_root:
                self.log(f"tick {number} -> {status.name}")
                self.point(InterruptionPoint("tick", number), immediate=False)
            return status

        return execute_tick

    def _check_no_cleanup_running(self, ticked: TreeNode) -> None:
        for tap in self.live.values():
            if tap.halted and not tap.ended:
                run = tap.run_state
                if run is not None and getattr(run, "given_up", False):
                    continue  # its halt timed out (HaltTimeoutError): the tree went on
                self.problem(
                    f"'{ticked.full_path}' was ticked while the cleanup of the halted "
                    f"coroutine of '{tap.node.full_path}' was still running"
                )

    def _wrap_halt(self, node: TreeNode, state: _NodeState) -> Callable[[], None]:
        original = node.halt_node

        def halt_node() -> None:
            if node.status is not RUNNING:
                original()
                return
            state.halts += 1
            self.log(f"halt {node.full_path}")
            tap = self.live.get(node)
            if tap is not None:
                tap.halted = True
            state.halting += 1
            try:
                original()
            finally:
                state.halting -= 1

        return halt_node

    def _wrap_on_halted_script(
        self, node: TreeNode, state: _NodeState
    ) -> Callable[[Callable[..., object]], None]:
        original: Callable[[Callable[..., object]], None] = node._run_on_halted

        def run_on_halted(script: Callable[..., object]) -> None:
            state.on_halted_runs += 1
            self.log(f"_onHalted of {node.full_path}")
            for descendant in _subtree(node):
                tap = self.live.get(descendant)
                if tap is not None and tap.halted:
                    self.problem(
                        f"the _onHalted of '{node.full_path}' ran before the cleanup of the "
                        f"halted coroutine of '{descendant.full_path}' had finished"
                    )
            original(script)

        return run_on_halted

    def _wrap_on_halted(self, node: StatefulActionNode, state: _NodeState) -> Callable[[], None]:
        original = node.on_halted

        def on_halted() -> None:
            state.on_halted_calls += 1
            self.log(f"on_halted of {node.full_path}")
            original()

        return on_halted

    def _wrap_coroutine(self, node: CoroActionNode) -> Callable[[], Coroutine[Any, Any, object]]:
        original = node._coroutine

        def coroutine() -> Coroutine[Any, Any, object]:
            tap = _Tap(self, node, original())
            self.taps.append(tap)
            self.live[node] = tap
            return tap.run()

        return coroutine

    def changed(self, node: TreeNode, prev: NodeStatus, status: NodeStatus) -> None:
        self.log(f"{node.full_path} {prev.name}->{status.name}")
        tap = self.live.get(node)
        started_before = tap is not None and tap.started and not tap.late
        if (
            self.forbid_late_starts
            and self.cancel_requested
            and prev is IDLE
            and status is RUNNING
            and not started_before  # its coroutine began before: the start ends, no new one
        ):
            self.problem(
                f"'{node.full_path}' was started (IDLE->RUNNING, tick {self.ticks}) after the "
                "cancellation had been requested"
            )
        if prev is RUNNING and status is IDLE:
            state = self.states.get(node)
            if state is not None and not state.halting and not state.ticking:
                self.problem(
                    f"'{node.full_path}' went from RUNNING to IDLE without being halted: its "
                    "halt, cleanup and _onHalted were skipped"
                )

    # -- the checks after a run ---------------------------------------------------------------
    def check_nodes(self) -> None:
        for node, state in self.states.items():
            path = node.full_path
            if node.status is RUNNING:
                self.problem(f"'{path}' is still RUNNING after the scenario: it was never halted")
            conditions = node._conditions
            if (
                conditions is not None
                and conditions.on_halted is not None
                and state.on_halted_runs != state.halts
            ):
                self.problem(
                    f"'{path}' was halted {state.halts} time(s) while RUNNING but its "
                    f"_onHalted ran {state.on_halted_runs} time(s)"
                )
            if isinstance(node, StatefulActionNode) and state.on_halted_calls != state.halts:
                self.problem(
                    f"'{path}' was halted {state.halts} time(s) while RUNNING but its "
                    f"on_halted() was called {state.on_halted_calls} time(s)"
                )
        for tap in self.taps:
            if tap.started and not tap.ended:
                self.problem(
                    f"the coroutine of '{tap.node.full_path}' is still running after the "
                    "scenario: its task was left behind"
                )
        if self.tree.in_scope:
            self.problem("the tree's scope is still open after the scenario")


def _describe(error: BaseException | None) -> str:
    """``Type: message``; the leaves of an exception group, which say what happened."""
    if error is None:
        return "nothing"
    if isinstance(error, anyio.get_cancelled_exc_class()):
        # Its message names tasks by address (trio): traces must compare equal across runs.
        return type(error).__name__
    if _children(error):
        leaves: list[BaseException] = []
        stack: list[BaseException] = [error]
        while stack:
            current = stack.pop()
            children = _children(current)
            if children:
                stack.extend(reversed(children))
            else:
                leaves.append(current)
        return f"{type(error).__name__}({'; '.join(_describe(leaf) for leaf in leaves)})"
    return f"{type(error).__name__}: {error}"


def _children(error: BaseException) -> tuple[BaseException, ...]:
    # Duck-typed: Python 3.10 has exception groups only through the exceptiongroup backport.
    children = getattr(error, "exceptions", None)
    return children if isinstance(children, tuple) else ()


def _patch(obj: object, name: str, value: object) -> None:
    """Shadow a method of one instance (the class and the other instances keep theirs)."""
    setattr(obj, name, value)


def _subtree(node: TreeNode) -> Iterator[TreeNode]:
    # Iterative: trees may be deep.
    stack = [node]
    while stack:
        current = stack.pop()
        yield current
        stack.extend(current.iter_children())


# -- tasks ----------------------------------------------------------------------------------
def _backend() -> str:
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return "trio"
    return "asyncio"


def _live_tasks() -> dict[object, str]:
    """Every task alive now -> its name."""
    if _backend() == "asyncio":
        return {t: t.get_name() for t in asyncio.all_tasks() if not t.done()}
    import trio

    tasks: dict[object, str] = {}
    stack = [trio.lowlevel.current_root_task()]
    while stack:
        task = stack.pop()
        if task is None:  # pragma: no cover - only outside trio.run
            continue
        tasks[task] = task.name
        for nursery in task.child_nurseries:
            stack.extend(nursery.child_tasks)
    return tasks


def _deterministic_scheduler(seed: int) -> Callable[[], None]:
    """Make trio schedule every run in the same order; returns the undo.

    trio runs the tasks woken together in an order it shuffles with a private, unseeded
    ``random.Random``, and breaks ties between equal deadlines by object ids. Its private
    switch ``_ALLOW_DETERMINISTIC_SCHEDULING`` (the one pytest-trio turns on under
    Hypothesis) sorts each batch by task creation order before a shuffle with that generator,
    which is seeded here. asyncio needs nothing: its queues are FIFO.
    """
    if _backend() != "trio":
        return lambda: None
    try:
        from trio._core import _run
    except ImportError:  # pragma: no cover - a trio without that module
        return lambda: None
    generator = getattr(_run, "_r", None)
    seed_method = getattr(generator, "seed", None)
    if not callable(seed_method) or not hasattr(_run, "_ALLOW_DETERMINISTIC_SCHEDULING"):
        return lambda: None  # pragma: no cover - another trio
    seed_method(seed)
    previous = _run._ALLOW_DETERMINISTIC_SCHEDULING
    _patch(_run, "_ALLOW_DETERMINISTIC_SCHEDULING", True)

    def undo() -> None:
        _patch(_run, "_ALLOW_DETERMINISTIC_SCHEDULING", previous)

    return undo


# -- running --------------------------------------------------------------------------------
async def _run_scenario(
    tree_factory: TreeFactory,
    scenario: Scenario,
    target: InterruptionPoint | None,
    seed: int,
    forbid_late_starts: bool,
    native: bool,
) -> tuple[PointResult, list[InterruptionPoint]]:
    backend = _backend()
    undo_scheduler = _deterministic_scheduler(seed)
    try:
        return await _run_instrumented(
            tree_factory,
            scenario,
            target,
            forbid_late_starts,
            backend,
            native and backend == "asyncio",
        )
    finally:
        undo_scheduler()


async def _run_instrumented(
    tree_factory: TreeFactory,
    scenario: Scenario,
    target: InterruptionPoint | None,
    forbid_late_starts: bool,
    backend: str,
    native: bool,
) -> tuple[PointResult, list[InterruptionPoint]]:
    tree = tree_factory()
    probe = _Probe(tree, target)
    probe.forbid_late_starts = forbid_late_starts
    before = _live_tasks()
    scope = anyio.CancelScope()
    fire = anyio.Event()
    finished = False
    requested = False
    #: With ``native``: the asyncio task running the scenario, cancelled by ``task.cancel()``.
    task: asyncio.Task[object] | None = None

    def cancel_now() -> None:
        nonlocal requested
        if finished:
            probe.log(f"** the cancellation ({target}) came after the scenario had returned")
            return
        requested = probe.cancel_requested = True
        if task is not None:
            probe.log(f"** cancelled natively from outside ({target})")
            task.cancel()
        else:
            probe.log(f"** cancelled from outside ({target})")
            scope.cancel()

    async def call() -> object:
        return await scenario(tree)

    def on_target(immediate: bool) -> None:
        if immediate:
            cancel_now()
        else:
            fire.set()

    async def canceller() -> None:
        await fire.wait()
        cancel_now()

    probe.on_target = on_target
    outcome: Outcome = "cancelled"
    value: object = None
    error: Exception | None = None
    try:
        async with anyio.create_task_group() as group:
            group.start_soon(canceller)
            with scope:
                try:
                    if native:
                        task = asyncio.get_running_loop().create_task(call())
                        value = await task
                    else:
                        value = await scenario(tree)
                    outcome = "returned"
                except asyncio.CancelledError:
                    if task is None or not task.cancelled():
                        raise
                    outcome = "cancelled"
                except Exception as exc:
                    error = exc
                    outcome = "raised"
                finished = True
                if outcome == "returned" and requested:
                    # The cancellation came while the scenario waited in a shielded part
                    # (its last halts) and it returned without another checkpoint: the
                    # cancellation must still be pending, for the caller's next checkpoint.
                    await anyio.lowlevel.checkpoint()
            finished = True
            group.cancel_scope.cancel()
    finally:
        probe.close()

    # A native cancellation that a scenario returned from is lost: nothing holds it.
    pending = scope.cancelled_caught and task is None
    if outcome == "returned":
        probe.log(f"the scenario returned {value!r}")
        if requested and pending:
            probe.log("the cancellation was still pending: the caller's next checkpoint got it")
    elif outcome == "raised":
        probe.log(f"the scenario raised {_describe(error)}")
    else:
        probe.log("the cancellation reached the caller")

    probe.check_nodes()
    left = {task: name for task, name in _live_tasks().items() if task not in before}
    if left:
        names = ", ".join(sorted(left.values()))
        probe.problem(f"{len(left)} task(s) started during the run are still alive: {names}")

    if target is None:
        if outcome == "raised":
            probe.problem(f"the scenario raised {_describe(error)}")
    elif not probe.reached:
        outcome = "not reached"
    elif not requested:
        outcome = "finished first"
    elif outcome == "returned" and not pending:
        probe.problem(
            f"the cancellation did not reach the caller: the scenario returned {value!r} and "
            "the cancellation was no longer pending"
        )
    elif outcome == "raised":
        probe.problem(f"the scenario raised {_describe(error)} instead of the cancellation")
    result = PointResult(target, outcome, probe.problems, probe.trace, backend)
    return result, probe.points


async def explore_cancellation(
    tree_factory: TreeFactory,
    scenario: Scenario,
    *,
    max_points: int | None = None,
    check: bool = True,
    seed: int = 0,
    forbid_late_starts: bool = False,
    native: bool = False,
) -> CancellationReport:
    """Run ``scenario`` once, then once per interruption point, cancelled there; check each.

    Args:
        tree_factory: returns a fresh tree for each run (its factory, blackboard and any
            shared state made anew: runs must not leak into each other).
        scenario: drives the tree, e.g. ``lambda tree: tree.tick_while_running()``; it must
            return normally when not cancelled.
        max_points: explore at most this many points (the first ones), e.g. for huge runs.
        check: raise ``CancellationViolation`` at the first run that breaks an invariant
            (``False``: explore every point and return the report).
        seed: the seed of trio's scheduling order in every run (asyncio's is fixed anyway).
        forbid_late_starts: also require that nothing starts (no node IDLE->RUNNING, no
            action coroutine) once the cancellation was requested: a stricter invariant than
            the four above.
        native: on asyncio, cancel the scenario's task with ``task.cancel()`` (what
            ``asyncio.timeout()`` and frameworks do) instead of an anyio cancel scope.

    Returns:
        The report: the points and the outcome of each run.

    Raises:
        CancellationViolation: with ``check``, the first run that broke an invariant: its
            point, the problems and the trace that led there.
    """
    reference, points = await _run_scenario(
        tree_factory, scenario, None, seed, forbid_late_starts, native
    )
    total = len(points)
    if check and reference.problems:
        raise CancellationViolation(reference, 0, total)
    if max_points is not None:
        points = points[:max_points]
    results: list[PointResult] = []
    for index, point in enumerate(points, 1):
        result, _ = await _run_scenario(
            tree_factory, scenario, point, seed, forbid_late_starts, native
        )
        results.append(result)
        if check and result.problems:
            raise CancellationViolation(result, index, total)
    return CancellationReport(reference, points, results)
