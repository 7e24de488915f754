"""ReactiveFallback: a fallback that re-checks every child on every tick
(BT.CPP src/controls/reactive_fallback.cpp)."""

from __future__ import annotations

__all__ = ("ReactiveFallback",)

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


class ReactiveFallback(ControlNode):
    """Ticks every child from the first one on every tick until one succeeds; fails when all
    of them fail in the same tick. Typically "goal already reached?" conditions first, then
    one asynchronous action that reaches the goal.

    - child FAILURE -> tick the next child; after the last one, reset every child and return
      FAILURE.
    - child RUNNING -> halt every other child (a later RUNNING one is halted, the earlier
      completed ones are reset), return RUNNING.
    - child SUCCESS -> halt and reset every child, return SUCCESS.
    - child SKIPPED -> reset it (so its pre-conditions are evaluated again next tick) and go
      on; when every child was skipped in this tick, return SKIPPED instead of FAILURE.
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    At most one child should be asynchronous; ``ReactiveFallback.enable_exception(True)``
    turns a RUNNING child other than the first one seen since the node started into a
    ``LogicError``.

    Example::

        <ReactiveFallback>
            <AtGoal/>
            <MoveToGoal goal="{goal}"/>
        </ReactiveFallback>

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
        ReactiveFallback.throw_if_multiple_running = enable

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
            if result is FAILURE:
                all_skipped = False
            elif result is RUNNING:
                return self._on_running(child)
            elif result is SUCCESS:
                self.reset_children()
                return SUCCESS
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
        return SKIPPED if all_skipped else FAILURE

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
                "[ReactiveFallback]: only a single child can return RUNNING.\n"
                "This throw can be disabled with ReactiveFallback.enable_exception(False)"
            )
        return RUNNING

    def halt(self) -> None:
        self._running_child = -1
        ControlNode.halt(self)
