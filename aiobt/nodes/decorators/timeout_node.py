"""TimeoutNode: the ``Timeout`` decorator (BT.CPP src/decorators/timeout_node.cpp)."""

from __future__ import annotations

__all__ = ("TimeoutNode",)

from typing import TYPE_CHECKING, ClassVar, Final

from ...errors import TreeStateError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig, TreeNode
from ._msec_port import MsecPort

if TYPE_CHECKING:
    from ..._timers import TimerHandle

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

MSEC: Final = "msec"


class TimeoutNode(DecoratorNode):
    """Halts its child if it is still RUNNING ``msec`` milliseconds after it started.

    The tick that starts the node arms a timer (none for ``msec="0"``: the node is then a
    pass-through). Until the deadline:

    - child SUCCESS or FAILURE -> the timer is cancelled, the child is reset, the same
      status;
    - child RUNNING -> RUNNING;
    - child SKIPPED -> the timer is cancelled, SKIPPED.

    At the deadline, on the event loop and not inside a tick (as BT.CPP's timer thread): if
    the child is RUNNING it is halted (a coroutine child's task is cancelled, its cleanup
    awaited, then its ``_onHalted`` run; a tick in progress finishes first) and the tree is
    woken; the next tick returns FAILURE without ticking the child.

    ``msec`` is read on every tick, used when the node starts: missing or unreadable ->
    error "Missing parameter [msec] in TimeoutNode" when ticked; a negative literal fails
    the load.

    Example::

        <Timeout msec="5000">
            <Action ID="KeepYourBreath"/>
        </Timeout>

    Ports:
        msec (int >= 0, required): after a certain amount of time, halt() the child if it
            is still running.

    Halt: cancels the timer and halts the child if it is RUNNING; the next start arms a
    new timer.

    Differs from BT.CPP: the timer is a callback in the tree's timer heap on the event loop,
    not a thread; an idle tree full of armed Timeouts uses no CPU. A SKIPPED child cancels
    the timer: the node ends IDLE after SKIPPED (see ``DecoratorNode``), so its run is over
    and the next tick arms a new deadline. BT.CPP leaves the timer armed and the node
    RUNNING until a parent halts it.
    """

    #: While RUNNING it only ticks its RUNNING child: quiet when that child is.
    _forwards_quiet: ClassVar[bool] = True

    ports: ClassVar[PortsList] = (
        input_port(
            MSEC,
            int,
            description="After a certain amount of time, halt() the child if it is still running.",
            type_name="unsigned int",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._msec = MsecPort(config, MSEC, "TimeoutNode")
        #: A run is in progress: the deadline (if any) was armed by its first tick.
        self._started = False
        #: Set by the timer callback after it halted the child; the next tick fails.
        self._child_halted = False
        # Invariant: not None only while a run is in progress and its deadline has not passed.
        self._timer: TimerHandle | None = None

    def tick(self) -> NodeStatus:
        msec = self._msec.read(self)
        if not self._started:
            self._started = True
            if self.status is not RUNNING:
                self.set_status(RUNNING)
            self._child_halted = False
            if msec > 0:
                context = self._context
                if context is None:
                    raise TreeStateError(f"Timeout node '{self.full_path}' is not part of a tree")
                self._timer = context.call_later(msec / 1000.0, self._on_deadline)
        if self._child_halted:
            self._started = False
            return FAILURE
        child = self.child
        result = child.execute_tick()
        if result is SUCCESS or result is FAILURE:
            self._started = False
            if self._timer is not None:
                self._cancel_timer()
            child.reset_status()  # completed: nothing to halt
        elif result is SKIPPED:
            # The node ends IDLE (see DecoratorNode): no parent will halt it, so the run
            # ends here, and its timer with it.
            self._started = False
            self._cancel_timer()
        return result

    def _on_deadline(self) -> None:
        """Timer callback, in the tree's timer task."""
        self._timer = None
        child = self._child
        if child is not None and child.status is RUNNING:
            self._child_halted = True
            self.reset_child()
            self._wake()  # quiet parents (Parallel) must tick this node again
            self.emit_wake_up()

    def _cancel_timer(self) -> None:
        timer = self._timer
        if timer is not None:
            self._timer = None
            timer.cancel()

    def halt(self) -> None:
        self._started = False
        self._cancel_timer()
        super().halt()

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
