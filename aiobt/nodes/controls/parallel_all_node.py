"""ParallelAllNode: the ``ParallelAll`` control, every child run to completion
(BT.CPP src/controls/parallel_all_node.cpp)."""

from __future__ import annotations

__all__ = ("MAX_FAILURES", "ParallelAllNode")

from typing import ClassVar, Final

from ...errors import BlackboardError, LogicError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig
from .parallel_node import resolve_threshold

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

MAX_FAILURES: Final = "max_failures"


class ParallelAllNode(ControlNode):
    """Ticks all its children in each tick and waits until every one of them completed; never
    halts a child early. The result is decided by the number of failures.

    - child SUCCESS / FAILURE -> recorded as completed (a failure is counted); not ticked
      again until the node completes.
    - child RUNNING -> the next child is ticked; RUNNING while some child has not completed.
    - child SKIPPED -> counts as done for this tick only (ticked again next time); SKIPPED
      when every child was skipped in this tick.
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    When the completed and skipped children make up all of them: FAILURE if at least
    ``max_failures`` children failed, else SUCCESS; every child is reset. So
    ``max_failures="0"`` always fails and ``-1`` fails only when every child failed.

    ``max_failures`` is read on every tick; a threshold above the number of children raises
    ``LogicError`` "Number of children is less than threshold. Can never fail.".

    Example::

        <ParallelAll max_failures="2">
            <CheckCamera/>
            <CheckLidar/>
            <CheckRadar/>
        </ParallelAll>

    Ports:
        max_failures (int, default 1): if the number of children returning FAILURE reaches
            this value, ParallelAll returns FAILURE; negative values count from the end
            (-1 = all of them).

    Halt: halts the RUNNING children, resets every child and forgets the completed ones and
    the failure count.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            MAX_FAILURES,
            int,
            1,
            # BT.CPP's description, shown in Groot2's palette; the class docstring
            # says exactly when it fails.
            "If the number of children returning FAILURE exceeds this value, ParallelAll "
            "returns FAILURE",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Indices of the children that returned SUCCESS or FAILURE in the current run.
        self._completed: set[int] = set()
        #: Failures among ``_completed``.
        self._failure = 0
        #: Indices of the children to tick: neither completed nor quiet (see ParallelNode).
        self._active: set[int] = set()

    def tick(self) -> NodeStatus:
        try:
            max_failures = int(self.get_input(MAX_FAILURES))
        except BlackboardError as exc:
            raise BlackboardError(
                f"Missing parameter [{MAX_FAILURES}] in ParallelNode", exc.key
            ) from exc
        children = self.children
        count = len(children)
        threshold = resolve_threshold(max_failures, count)
        if count < threshold:
            raise LogicError("Number of children is less than threshold. Can never fail.")
        completed = self._completed
        active = self._active
        if self.status is not RUNNING:
            self.set_status(RUNNING)
            active.update(range(count))
        skipped = 0
        # Only children that can have changed are ticked (see ParallelNode._active); the
        # result is decided once all are done, so the order of the others does not matter.
        for index in range(count) if len(active) == count else sorted(active):
            child = children[index]
            result = child.execute_tick()
            if result is RUNNING:
                if child._quiet:
                    active.discard(index)
            elif result is SUCCESS:
                completed.add(index)
                active.discard(index)
            elif result is FAILURE:
                completed.add(index)
                active.discard(index)
                self._failure += 1
            elif result is SKIPPED:
                skipped += 1
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        if skipped == count:
            return SKIPPED
        if skipped + len(completed) >= count:
            self.halt_children(0)
            completed.clear()
            active.clear()
            result = FAILURE if self._failure >= threshold else SUCCESS
            self._failure = 0
            return result
        self._quiet = not active and self._may_be_quiet()
        return RUNNING

    def _child_woke(self, index: int) -> None:
        self._active.add(index)

    def halt(self) -> None:
        self._completed.clear()
        self._active.clear()
        self._failure = 0
        self._quiet = False
        ControlNode.halt(self)
