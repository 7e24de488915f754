"""SleepNode: the ``Sleep`` action (BT.CPP actions/sleep_node.h, src/actions/sleep_node.cpp)."""

from __future__ import annotations

__all__ = ("SleepNode",)

from typing import ClassVar, Final

from ...errors import BlackboardError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ._timer_action import TimerActionNode

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS

MSEC: Final = "msec"


class SleepNode(TimerActionNode):
    """Stays RUNNING for ``msec`` milliseconds, then returns SUCCESS.

    - ``msec == 0`` -> SUCCESS in the tick that starts it;
    - otherwise the first tick arms a timer on the tree's event loop and returns RUNNING;
      ticks before the timer fires return RUNNING;
    - the timer fires -> the tree is woken (``tick_while_running`` ticks again at once) and
      the next tick returns SUCCESS;
    - a negative ``msec`` -> error "Invalid [msec] in SleepNode ..." when ticked; no
      ``msec`` -> error "Missing parameter [msec] in SleepNode" when ticked.

    Example::

        <Sequence>
            <Action ID="OpenGripper"/>
            <Sleep msec="500"/>
            <Action ID="CloseGripper"/>
        </Sequence>

    Ports:
        msec (int, required): how long to stay RUNNING, in milliseconds.

    Halt: cancels the timer (it never fires, nothing is woken); the next start waits the
    full ``msec`` again.

    Differs from BT.CPP: the timer is an entry in the tree's timer heap, served by one task
    on the event loop, not a thread per node; 10,000 sleeping nodes cost 10,000 heap entries.
    """

    ports: ClassVar[PortsList] = (input_port(MSEC, int, type_name="unsigned int"),)

    def on_start(self) -> NodeStatus:
        try:
            msec = self.get_input(MSEC)
        except BlackboardError as exc:
            raise BlackboardError(
                f"Missing parameter [{MSEC}] in SleepNode ({exc})", MSEC
            ) from None
        if msec < 0:
            raise BlackboardError(
                f"Invalid [{MSEC}] in SleepNode: {msec} (it must be 0 or more)", MSEC
            )
        if msec == 0:
            return SUCCESS
        return self._start_timer(msec / 1000.0)

    def on_running(self) -> NodeStatus:
        return SUCCESS if self._timer_fired() else RUNNING
