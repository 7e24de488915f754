"""SleepNode: the ``Sleep`` action (BT.CPP actions/sleep_node.h, src/actions/sleep_node.cpp)."""

from __future__ import annotations

__all__ = ("SleepNode",)

from typing import TYPE_CHECKING, ClassVar, Final

from ...errors import BlackboardError, TreeStateError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..coroutine import StatefulActionNode
from ..tree_node import NodeConfig

if TYPE_CHECKING:
    from ..._timers import TimerHandle

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS

MSEC: Final = "msec"


class SleepNode(StatefulActionNode):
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

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        # Invariant: _timer is not None only while the node is RUNNING and waiting.
        self._timer: TimerHandle | None = None
        #: Set by the timer callback; consumed by the next on_running().
        self._fired = False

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
        context = self._context
        if context is None:
            raise TreeStateError(f"Sleep node '{self.full_path}' is not part of a tree")
        self._cancel_timer()
        self._fired = False
        self._timer = context.call_later(msec / 1000.0, self._on_timer)
        self._quiet = self._may_be_quiet()
        return RUNNING

    def on_running(self) -> NodeStatus:
        if self._fired:
            self._fired = False
            return SUCCESS
        self._quiet = self._may_be_quiet()
        return RUNNING

    def on_halted(self) -> None:
        self._quiet = False
        self._cancel_timer()
        self._fired = False

    def _on_timer(self) -> None:
        self._timer = None
        self._fired = True
        self._wake()
        self.emit_wake_up()

    def _cancel_timer(self) -> None:
        timer = self._timer
        if timer is not None:
            self._timer = None
            timer.cancel()
