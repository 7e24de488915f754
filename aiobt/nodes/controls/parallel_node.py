"""ParallelNode: the ``Parallel`` control, children ticked side by side until a success or
failure threshold is reached (BT.CPP src/controls/parallel_node.cpp)."""

from __future__ import annotations

__all__ = ("FAILURE_COUNT", "SUCCESS_COUNT", "ParallelNode", "resolve_threshold")

from typing import ClassVar, Final

from ...errors import BlackboardError, LogicError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

SUCCESS_COUNT: Final = "success_count"
FAILURE_COUNT: Final = "failure_count"


def resolve_threshold(value: int, count: int) -> int:
    """A threshold as a number of children: a negative ``value`` counts from the end, as a
    Python index does (-1 means all ``count`` children), and never goes below 0."""
    if value < 0:
        return max(count + value + 1, 0)
    return value


class ParallelNode(ControlNode):
    """Ticks all its children in each tick, the only control with several RUNNING children;
    completes as soon as enough of them succeeded, or when success became impossible.

    A child that completed is not ticked again until the node completes. After each child
    (ticked or already completed), the thresholds are checked:

    - SUCCESS when at least ``success_count`` children succeeded, or, with a negative
      ``success_count``, when the successes plus the children skipped in this tick reach it.
      The RUNNING children are halted and every child is reset.
    - FAILURE when ``failure_count`` children failed, or when too few children are left to
      reach ``success_count`` (so with the defaults one failure is enough). The RUNNING
      children are halted and every child is reset.

    Per child status:

    - child SUCCESS / FAILURE -> recorded as completed, counted, thresholds checked.
    - child RUNNING -> the next child is ticked; RUNNING when no threshold is reached.
    - child SKIPPED -> counted for this tick only (ticked again next time); SKIPPED when every
      child was skipped in this tick (unless a negative ``success_count`` made that a SUCCESS,
      as the default ``-1`` does).
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    Both ports are read on every tick. More children needed than there are raises
    ``LogicError`` "Number of children is less than threshold. Can never succeed." (or
    "... Can never fail.").

    Example::

        <Parallel success_count="1" failure_count="-1">
            <WaitForButton/>
            <Blink/>
        </Parallel>

    Ports:
        success_count (int, default -1): number of children that need to succeed to trigger
            a SUCCESS; negative values count from the end (-1 = all of them).
        failure_count (int, default 1): number of children that need to fail to trigger a
            FAILURE; negative values count from the end.

    Halt: halts the RUNNING children, resets every child and forgets the completed ones and
    the counts.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            SUCCESS_COUNT,
            int,
            -1,
            "number of children that need to succeed to trigger a SUCCESS",
        ),
        input_port(
            FAILURE_COUNT,
            int,
            1,
            "number of children that need to fail to trigger a FAILURE",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Indices of the children that returned SUCCESS or FAILURE in the current run.
        #: Invariant: len(_completed) == _success + _failure.
        self._completed: set[int] = set()
        self._success = 0
        self._failure = 0
        #: Indices of the children to tick: neither completed nor quiet. Invariant: a child
        #: left out is completed, or RUNNING and quiet (it calls ``_child_woke`` when that
        #: ends), so ticking only these children gives the result ticking all of them would,
        #: at a cost in proportion to what changed.
        self._active: set[int] = set()
        #: The thresholds read on the previous tick; a change makes every child active.
        self._ports: tuple[int, int] | None = None

    def _read(self, port: str) -> int:
        try:
            return int(self.get_input(port))
        except BlackboardError as exc:
            raise BlackboardError(f"Missing parameter [{port}] in ParallelNode", exc.key) from exc

    def tick(self) -> NodeStatus:
        success_count = self._read(SUCCESS_COUNT)
        failure_count = self._read(FAILURE_COUNT)
        children = self.children
        count = len(children)
        required_success = resolve_threshold(success_count, count)
        required_failure = resolve_threshold(failure_count, count)
        if count < required_success:
            raise LogicError("Number of children is less than threshold. Can never succeed.")
        if count < required_failure:
            raise LogicError("Number of children is less than threshold. Can never fail.")
        completed = self._completed
        active = self._active
        if self.status is not RUNNING:
            self.set_status(RUNNING)
            active.update(range(count))
        ports = (success_count, failure_count)
        if ports != self._ports:
            # Thresholds read from the blackboard changed: visit every child, as BT.CPP does.
            self._ports = ports
            active.update(i for i in range(count) if i not in completed)
        skipped = 0
        order = range(count) if len(active) == count else sorted(active)
        for index in order:
            child = children[index]
            result = child.execute_tick()
            if result is RUNNING:
                if child._quiet:
                    active.discard(index)
            elif result is SUCCESS:
                completed.add(index)
                active.discard(index)
                self._success += 1
            elif result is FAILURE:
                completed.add(index)
                active.discard(index)
                self._failure += 1
            elif result is SKIPPED:
                skipped += 1
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
            # Checked after every child, as in BT.CPP; the counts only change at a child that
            # was ticked, so checking after the others too would find the same.
            succeeded = self._success
            if succeeded >= required_success or (
                success_count < 0 and succeeded + skipped >= required_success
            ):
                self._clear()
                self.reset_children()
                return SUCCESS
            failed = self._failure
            if count - failed < required_success or failed == required_failure:
                self._clear()
                self.reset_children()
                return FAILURE
        self._quiet = not active and self._may_be_quiet()
        return SKIPPED if skipped == count else RUNNING

    def _child_woke(self, index: int) -> None:
        self._active.add(index)

    def _clear(self) -> None:
        self._completed.clear()
        self._success = 0
        self._failure = 0
        self._active.clear()
        self._ports = None

    def halt(self) -> None:
        self._clear()
        self._quiet = False
        ControlNode.halt(self)
