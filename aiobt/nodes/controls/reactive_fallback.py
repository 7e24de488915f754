"""ReactiveFallback: a fallback that re-checks every child on every tick
(BT.CPP src/controls/reactive_fallback.cpp)."""

from __future__ import annotations

__all__ = ("ReactiveFallback",)

from typing import ClassVar

from ...status import NodeStatus
from ._reactive import ReactiveNode


class ReactiveFallback(ReactiveNode):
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

    _continue: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _stop: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _label: ClassVar[str] = "ReactiveFallback"

    #: Raise when a second child returns RUNNING; process-wide, like BT.CPP's static flag.
    throw_if_multiple_running: ClassVar[bool] = False

    @staticmethod
    def enable_exception(enable: bool) -> None:
        """Raise ``LogicError`` when more than one child returns RUNNING (off by default)."""
        ReactiveFallback.throw_if_multiple_running = enable
