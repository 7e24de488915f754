"""ReactiveSequence: a sequence that re-checks every child on every tick
(BT.CPP src/controls/reactive_sequence.cpp)."""

from __future__ import annotations

__all__ = ("ReactiveSequence",)

from typing import ClassVar

from ...status import NodeStatus
from ._reactive import ReactiveNode


class ReactiveSequence(ReactiveNode):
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

    _continue: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _stop: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _label: ClassVar[str] = "ReactiveSequence"

    #: Raise when a second child returns RUNNING; process-wide, like BT.CPP's static flag.
    throw_if_multiple_running: ClassVar[bool] = False

    @staticmethod
    def enable_exception(enable: bool) -> None:
        """Raise ``LogicError`` when more than one child returns RUNNING (off by default)."""
        ReactiveSequence.throw_if_multiple_running = enable
