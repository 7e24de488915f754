"""ReactiveSequence: a sequence that re-checks every child on every tick
(BT.CPP src/controls/reactive_sequence.cpp)."""

from __future__ import annotations

__all__ = ("ReactiveSequence",)

from typing import ClassVar

from ...errors import LogicError
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


class ReactiveSequence(ControlNode):
    """Ticks every child from the first one on every tick; succeeds when all of them succeed
    in the same tick. Typically conditions first, then one asynchronous action.

    - child SUCCESS -> tick the next child; after the last one, reset every child and return
      SUCCESS.
    - child RUNNING -> halt every other child (a later RUNNING one is halted, the earlier
      completed ones are reset), return RUNNING.
    - child FAILURE -> halt and reset every child, return FAILURE.
    - child SKIPPED -> reset it (so its pre-conditions are evaluated again next tick) and go
      on; when every child was skipped in this tick, return SKIPPED instead of SUCCESS.
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    At most one child should be asynchronous. With two, they take turns without end: when the
    first finishes the second starts, and the next tick restarts the first, which halts the
    second. ``ReactiveSequence.enable_exception(True)`` turns a RUNNING child other than the
    first one seen since the node started into a ``LogicError``.

    Example::

        <ReactiveSequence>
            <BatteryOK/>
            <PathIsClear/>
            <FollowPath path="{path}"/>
        </ReactiveSequence>

    Ports: none.

    Halt: halts the RUNNING child, resets every child and forgets which child ran.
    """

    #: Raise when a second child returns RUNNING; process-wide, like BT.CPP's static flag.
    throw_if_multiple_running: ClassVar[bool] = False

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Index of the first child that returned RUNNING since the node started, else -1.
        self._running_child = -1

    @staticmethod
    def enable_exception(enable: bool) -> None:
        """Raise ``LogicError`` when more than one child returns RUNNING (off by default)."""
        ReactiveSequence.throw_if_multiple_running = enable

    def tick(self) -> NodeStatus:
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._running_child = -1
            self.set_status(RUNNING)
        all_skipped = True
        children = self.children
        for child in children:
            result = child.execute_tick()
            if result is SUCCESS:
                all_skipped = False
            elif result is RUNNING:
                return self._on_running(child)
            elif result is FAILURE:
                self.reset_children()
                return FAILURE
            elif result is SKIPPED:
                if child.status is RUNNING:
                    child.halt_node()
                child.reset_status()
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        # reset_children(), inlined: this is the hot path of every completed run.
        for child in children:
            child_status = child.status
            if child_status is not IDLE:
                if child_status is RUNNING:
                    child.halt_node()
                child.reset_status()
        return SKIPPED if all_skipped else SUCCESS

    def _on_running(self, running: object) -> NodeStatus:
        children = self.children
        index = -1
        for position, child in enumerate(children):
            if child is running:
                index = position
                continue
            if child.status is RUNNING:
                child.halt_node()
            child.reset_status()
        if self._running_child == -1:
            self._running_child = index
        elif self.throw_if_multiple_running and self._running_child != index:
            raise LogicError(
                "[ReactiveSequence]: only a single child can return RUNNING.\n"
                "This throw can be disabled with ReactiveSequence.enable_exception(False)"
            )
        return RUNNING

    def halt(self) -> None:
        self._running_child = -1
        ControlNode.halt(self)
