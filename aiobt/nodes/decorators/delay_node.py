"""DelayNode: the ``Delay`` decorator (BT.CPP src/decorators/delay_node.cpp)."""

from __future__ import annotations

__all__ = ("DelayNode",)

from typing import TYPE_CHECKING, ClassVar, Final

from ...errors import TreeStateError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig
from ._msec_port import MsecPort

if TYPE_CHECKING:
    from ..._timers import TimerHandle

RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

DELAY_MSEC: Final = "delay_msec"


class DelayNode(DecoratorNode):
    """Waits ``delay_msec`` milliseconds, then ticks its child.

    The tick that starts the node arms a timer (even for ``delay_msec="0"``) and returns
    RUNNING without ticking the child; so do the ticks before the timer fires. When it
    fires (on the event loop) the tree is woken, and from the next tick on the child is
    ticked:

    - child SUCCESS or FAILURE -> the child is reset, the same status (the next start waits
      again);
    - child RUNNING -> RUNNING;
    - child SKIPPED -> SKIPPED (the next start waits again).

    The node never fails by itself. ``delay_msec`` is read on every tick, used when the
    node starts: missing or unreadable -> error "Missing parameter [delay_msec] in
    DelayNode" when ticked; a negative literal fails the load.

    Example::

        <Delay delay_msec="5000">
            <Action ID="KeepYourBreath"/>
        </Delay>

    Ports:
        delay_msec (int >= 0, required): tick the child after a few milliseconds.

    Halt: cancels the timer and halts the child if it is RUNNING; the next start waits the
    full delay again.

    Differs from BT.CPP: the timer is a callback in the tree's timer heap on the event loop,
    not a thread. A SKIPPED child ends the run: the node ends IDLE after SKIPPED (see
    ``DecoratorNode``), so the next tick waits again. BT.CPP keeps the node RUNNING with its
    delay over until a parent halts it: at the root, RUNNING, SKIPPED, SKIPPED... where aiobt
    gives RUNNING, SKIPPED, RUNNING, SKIPPED.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            DELAY_MSEC,
            int,
            description="Tick the child after a few milliseconds",
            type_name="unsigned int",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._msec = MsecPort(config, DELAY_MSEC, "DelayNode")
        #: A run is in progress: its timer was armed by its first tick.
        self._started = False
        #: The timer of the current run has fired.
        self._complete = False
        # Invariant: not None only while a run is in progress and waiting.
        self._timer: TimerHandle | None = None

    def tick(self) -> NodeStatus:
        msec = self._msec.read(self)
        if not self._started:
            context = self._context
            if context is None:
                raise TreeStateError(f"Delay node '{self.full_path}' is not part of a tree")
            self._complete = False
            self._started = True
            if self.status is not RUNNING:
                self.set_status(RUNNING)
            self._timer = context.call_later(msec / 1000.0, self._on_delay)
        if not self._complete:
            # Waiting on the timer: ticking again changes nothing until it fires.
            self._quiet = self._may_be_quiet()
            return RUNNING
        child = self.child
        result = child.execute_tick()
        if result is RUNNING:
            self._quiet = child._quiet and self._may_be_quiet()
            return RUNNING
        self._quiet = False
        if result is SUCCESS or result is FAILURE:
            self._started = False
            child.reset_status()  # completed: nothing to halt
        elif result is SKIPPED:
            # The node ends IDLE (see DecoratorNode): no parent will halt it, so the run
            # ends here; the next tick waits again.
            self._started = False
        return result

    def _on_delay(self) -> None:
        """Timer callback, in the tree's timer task."""
        self._timer = None
        self._complete = True
        self._wake()  # quiet parents (Parallel) must tick this node again
        self.emit_wake_up()

    def _cancel_timer(self) -> None:
        timer = self._timer
        if timer is not None:
            self._timer = None
            timer.cancel()

    def halt(self) -> None:
        self._started = False
        self._quiet = False
        self._cancel_timer()
        super().halt()
