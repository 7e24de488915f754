"""Scripted leaves: actions and conditions that return given statuses, with counters.

A scripted leaf is told what to return; it counts what the tree did to it. Each instance has
one cursor into its script: every call (a start, a tick of a running action, a condition's
tick, a run of a coroutine action) takes the next item, and the last item repeats. The
cursor is never rewound, not by a halt nor by a restart (the rules of the shared
conformance cases, BT.CPP ``tests/include/action_test_node.h``)::

    factory = BehaviorTreeFactory()
    move = register_scripted(factory, "MoveBase", ScriptedAction,
                             returns=[RUNNING, RUNNING, SUCCESS])
    tree = factory.create_tree_from_text(wrap_main("<MoveBase/>"))
    ...
    assert move["MoveBase"].counters == Counters(starts=1, runs=2)

The counters (``Counters``) mean, for every kind of leaf:

* ``starts``: the node left IDLE (``on_start``, or a coroutine run started);
* ``runs``: ticks while it was RUNNING (``on_running``, or a tick finding the task);
* ``ticks``: every tick that reached the node's own logic (``starts + runs`` for actions);
* ``halts``: the node was halted while RUNNING (``on_halted`` was called, or the node's task
  was cancelled);
* ``cleanups``: the cleanup after a halt finished (``on_halted`` returned, or the cancelled
  coroutine's cleanup ran to its end).
"""

from __future__ import annotations

__all__ = (
    "Counters",
    "ScriptedAction",
    "ScriptedCondition",
    "ScriptedCoroAction",
    "ScriptedNodes",
    "ScriptedSyncAction",
    "Step",
    "register_scripted",
)

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar, cast

import anyio

from ..errors import RegistrationError
from ..factory import BehaviorTreeFactory
from ..nodes.coroutine import CoroActionNode, StatefulActionNode
from ..nodes.leaf import ConditionNode, SyncActionNode
from ..nodes.tree_node import NodeConfig, TreeNode
from ..ports import PortInfo
from ..status import NodeStatus

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

#: A status, or its name (``"RUNNING"``).
StatusLike = NodeStatus | str


@dataclass(frozen=True)
class Counters:
    """What the tree did to one scripted leaf (see the module docstring for each field)."""

    starts: int = 0
    runs: int = 0
    ticks: int = 0
    halts: int = 0
    cleanups: int = 0


def _status(value: StatusLike) -> NodeStatus:
    if isinstance(value, NodeStatus):
        return value
    if isinstance(value, str):
        try:
            return NodeStatus[value.strip().upper()]
        except KeyError:
            pass
    names = ", ".join(s.name for s in NodeStatus)
    raise ValueError(f"expected a NodeStatus or one of {names} (got {value!r})")


_Item = TypeVar("_Item")


class _Script(Generic[_Item]):
    """Items taken in turn; the last one repeats."""

    def __init__(self, items: Sequence[_Item], what: str) -> None:
        if not items:
            raise ValueError(f"a scripted leaf needs at least one {what}")
        self.items = tuple(items)
        self.cursor = 0

    def next(self) -> _Item:
        item = self.items[min(self.cursor, len(self.items) - 1)]
        self.cursor += 1
        return item


def _statuses(returns: Sequence[StatusLike], allowed: tuple[NodeStatus, ...]) -> list[NodeStatus]:
    if isinstance(returns, (str, NodeStatus)):
        raise TypeError(f"returns must be a sequence of statuses (got {returns!r})")
    result = [_status(value) for value in returns]
    for status in result:
        if status not in allowed:
            raise ValueError(
                f"this scripted leaf may return {', '.join(s.name for s in allowed)} "
                f"(got {status.name})"
            )
    return result


class ScriptedAction(StatefulActionNode):
    """A stateful action: ``on_start`` and ``on_running`` return the next scripted status.

    Args:
        name: the instance name.
        config: the node's configuration.
        returns: the statuses it returns in turn (RUNNING, SUCCESS, FAILURE or SKIPPED); the
            last one repeats. Default: SUCCESS.
    """

    def __init__(
        self, name: str, config: NodeConfig, returns: Sequence[StatusLike] = (SUCCESS,)
    ) -> None:
        super().__init__(name, config)
        allowed = (RUNNING, SUCCESS, FAILURE, NodeStatus.SKIPPED)
        self._script = _Script(_statuses(returns, allowed), "status")
        self.starts = 0
        self.runs = 0
        self.halts = 0

    def on_start(self) -> NodeStatus:
        self.starts += 1
        return self._script.next()

    def on_running(self) -> NodeStatus:
        self.runs += 1
        return self._script.next()

    def on_halted(self) -> None:
        self.halts += 1

    @property
    def counters(self) -> Counters:
        """starts, runs, ticks (= starts + runs), halts, cleanups (= halts)."""
        return Counters(self.starts, self.runs, self.starts + self.runs, self.halts, self.halts)


class ScriptedSyncAction(SyncActionNode):
    """A synchronous action: each tick returns the next scripted SUCCESS or FAILURE.

    Args:
        name: the instance name.
        config: the node's configuration.
        returns: the statuses it returns in turn; the last one repeats. Default: SUCCESS.
    """

    def __init__(
        self, name: str, config: NodeConfig, returns: Sequence[StatusLike] = (SUCCESS,)
    ) -> None:
        super().__init__(name, config)
        allowed = (SUCCESS, FAILURE, NodeStatus.SKIPPED)
        self._script = _Script(_statuses(returns, allowed), "status")
        self.ticks = 0

    def tick(self) -> NodeStatus:
        self.ticks += 1
        return self._script.next()

    @property
    def counters(self) -> Counters:
        """starts (= ticks), ticks."""
        return Counters(starts=self.ticks, ticks=self.ticks)


class ScriptedCondition(ConditionNode):
    """A condition: each tick returns the next scripted SUCCESS or FAILURE.

    Args:
        name: the instance name.
        config: the node's configuration.
        returns: the statuses it returns in turn; the last one repeats. Default: SUCCESS.
    """

    def __init__(
        self, name: str, config: NodeConfig, returns: Sequence[StatusLike] = (SUCCESS,)
    ) -> None:
        super().__init__(name, config)
        allowed = (SUCCESS, FAILURE, NodeStatus.SKIPPED)
        self._script = _Script(_statuses(returns, allowed), "status")
        self.ticks = 0

    def tick(self) -> NodeStatus:
        self.ticks += 1
        return self._script.next()

    @property
    def counters(self) -> Counters:
        """ticks."""
        return Counters(ticks=self.ticks)


@dataclass(frozen=True)
class Step:
    """One run of a ``ScriptedCoroAction``: await ``seconds``, then end with ``outcome``.

    Attributes:
        seconds: how long the run awaits (``anyio.sleep``; 0 still suspends once).
        outcome: SUCCESS or FAILURE to return, or an exception to raise.
    """

    seconds: float
    outcome: NodeStatus | BaseException


#: What ``ScriptedCoroAction(steps=...)`` accepts for one step.
StepLike = Step | tuple[float, StatusLike | BaseException]


def _step(value: object) -> Step:
    if isinstance(value, Step):
        return value
    if isinstance(value, tuple) and len(value) == 2:
        seconds, outcome = value
        if isinstance(seconds, (int, float)) and not isinstance(seconds, bool) and seconds >= 0:
            if isinstance(outcome, BaseException):
                return Step(float(seconds), outcome)
            status = _status(outcome)
            if status in (SUCCESS, FAILURE):
                return Step(float(seconds), status)
    raise ValueError(
        f"a step is (seconds >= 0, SUCCESS | FAILURE | an exception to raise) (got {value!r})"
    )


class ScriptedCoroAction(CoroActionNode):
    """A coroutine action: each run awaits the next step's duration, then ends as it says.

    While the run awaits, the node is RUNNING. When it is halted, the coroutine is cancelled;
    its cleanup then awaits ``cleanup`` seconds (shielded, as a real action would stop its
    motors) before it lets the cancellation go.

    Args:
        name: the instance name.
        config: the node's configuration.
        steps: ``Step``\\s or ``(seconds, outcome)`` pairs, one per run, the last repeating:
            ``[(0.5, SUCCESS)]``, ``[(1, "FAILURE"), (1, SUCCESS)]``,
            ``[(0.1, ValueError("no path"))]``. Default: ``[(0.0, SUCCESS)]``.
        cleanup: seconds the cleanup after a halt takes.
    """

    def __init__(
        self,
        name: str,
        config: NodeConfig,
        steps: Sequence[StepLike] = ((0.0, SUCCESS),),
        cleanup: float = 0.0,
    ) -> None:
        super().__init__(name, config)
        if (
            isinstance(steps, (tuple, list))
            and len(steps) == 2
            and not isinstance(steps[0], (tuple, Step))
        ):
            raise TypeError(f"steps must be a sequence of steps: [{steps!r}], not {steps!r}")
        self._script = _Script([_step(step) for step in steps], "step")
        if cleanup < 0:
            raise ValueError(f"cleanup must be >= 0 seconds (got {cleanup!r})")
        self.cleanup = float(cleanup)
        self.starts = 0
        self.ticks = 0
        self.halts = 0
        self.cleanups = 0

    def tick(self) -> NodeStatus:
        self.ticks += 1
        return super().tick()

    def halt(self) -> None:
        if self.status is RUNNING:
            self.halts += 1
        super().halt()

    async def run(self) -> object:
        self.starts += 1
        step = self._script.next()
        try:
            await anyio.sleep(step.seconds)
        except anyio.get_cancelled_exc_class():
            with anyio.CancelScope(shield=True):
                await anyio.sleep(self.cleanup)
            self.cleanups += 1
            raise
        if isinstance(step.outcome, BaseException):
            raise step.outcome
        return step.outcome

    @property
    def counters(self) -> Counters:
        """starts, runs (ticks of a running node), ticks, halts, cleanups."""
        return Counters(
            self.starts, self.ticks - self.starts, self.ticks, self.halts, self.cleanups
        )


ScriptedNode = ScriptedAction | ScriptedCoroAction | ScriptedCondition | ScriptedSyncAction
N = TypeVar("N", bound=ScriptedNode)


class ScriptedNodes(Generic[N]):
    """The instances of one registered scripted leaf type, by instance name.

    ``nodes["MoveBase"]`` is the instance named ``MoveBase`` built last (the one of the tree
    created last); ``nodes.all("MoveBase")`` lists every one, oldest first.
    """

    def __init__(self, registration_id: str) -> None:
        self.registration_id = registration_id
        #: Every instance built, oldest first.
        self.instances: list[N] = []

    def __getitem__(self, name: str) -> N:
        for node in reversed(self.instances):
            if node.name == name:
                return node
        known = sorted({node.name for node in self.instances})
        raise KeyError(
            f"no instance named {name!r} of [{self.registration_id}] was built "
            f"(built: {known or 'none'})"
        )

    def all(self, name: str | None = None) -> list[N]:
        """Every instance (named ``name``, when given), oldest first."""
        return [n for n in self.instances if name is None or n.name == name]

    @property
    def only(self) -> N:
        """The single instance built.

        Raises:
            LookupError: none, or more than one, was built.
        """
        if len(self.instances) != 1:
            raise LookupError(
                f"[{self.registration_id}] has {len(self.instances)} instances, not one"
            )
        return self.instances[0]

    def clear(self) -> None:
        """Forget the instances built so far."""
        self.instances.clear()

    def __iter__(self) -> Iterator[N]:
        return iter(self.instances)

    def __len__(self) -> int:
        return len(self.instances)

    def __repr__(self) -> str:
        return f"<ScriptedNodes [{self.registration_id}] {[n.name for n in self.instances]}>"


def register_scripted(
    factory: BehaviorTreeFactory,
    registration_id: str,
    node_class: type[N],
    /,
    *,
    ports: Iterable[PortInfo] = (),
    **options: Any,
) -> ScriptedNodes[N]:
    """Register a scripted leaf type on ``factory``; every instance gets ``options``.

    Args:
        factory: the factory to register on.
        registration_id: the XML ID (``"MoveBase"``).
        node_class: ``ScriptedAction``, ``ScriptedCoroAction``, ``ScriptedCondition``,
            ``ScriptedSyncAction``, or a subclass.
        ports: the ports the type declares (the scripted leaves ignore them).
        **options: the constructor's keyword arguments: ``returns=[...]`` for the stateful
            and synchronous leaves, ``steps=[...]`` and ``cleanup=`` for the coroutine one.

    Returns:
        The handle that finds the instances by name.

    Raises:
        RegistrationError: the ID is taken, or ``node_class`` is not a scripted leaf.
        TypeError, ValueError: ``options`` that ``node_class`` refuses (checked at once).
    """
    scripted = (ScriptedAction, ScriptedCoroAction, ScriptedCondition, ScriptedSyncAction)
    candidate: object = node_class  # checked at run time: callers may have no type checker
    if not (isinstance(candidate, type) and issubclass(candidate, scripted)):
        raise RegistrationError(
            f"register_scripted({registration_id!r}, ...) needs one of "
            f"{', '.join(c.__name__ for c in scripted)} (got {node_class!r})"
        )
    _check_options(cast("type[ScriptedNode]", node_class), options)
    handle: ScriptedNodes[N] = ScriptedNodes(registration_id)

    def build(name: str, config: NodeConfig) -> TreeNode:
        node = node_class(name, config, **options)
        handle.instances.append(node)
        return node

    factory.register_builder(registration_id, build, node_class, ports)
    return handle


def _check_options(node_class: type[ScriptedNode], options: dict[str, Any]) -> None:
    """Build a throw-away instance, so that bad options fail at registration, not load."""
    from ..blackboard import Blackboard

    node_class("check", NodeConfig(Blackboard.create()), **options)
