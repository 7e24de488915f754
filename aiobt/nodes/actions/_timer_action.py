"""TimerActionNode: a stateful action that waits on one timer of the tree (``Sleep``, the
``async_delay`` of ``TestNode``)."""

from __future__ import annotations

__all__ = ("TimerActionNode",)

from typing import TYPE_CHECKING

from ...errors import TreeStateError
from ...status import NodeStatus
from ..coroutine import StatefulActionNode
from ..tree_node import NodeConfig

if TYPE_CHECKING:
    from ..._timers import TimerHandle

RUNNING = NodeStatus.RUNNING


class TimerActionNode(StatefulActionNode):
    """``_start_timer(seconds)`` arms the timer and returns RUNNING; ``_timer_fired()`` says
    (once) that it fired; halting cancels it. While it waits the node is quiet: the timer
    wakes it and the tree."""

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        # Invariant: _timer is not None only while the node is RUNNING and waiting.
        self._timer: TimerHandle | None = None
        #: Set by the timer callback; consumed by _timer_fired().
        self._fired = False

    def _start_timer(self, seconds: float) -> NodeStatus:
        context = self._context
        if context is None:
            raise TreeStateError(
                f"{self.registration_id} node '{self.full_path}' is not part of a tree"
            )
        if self._timer is not None:
            self._cancel_timer()
        self._fired = False
        self._timer = context.call_later(seconds, self._on_timer)
        self._quiet = self._may_be_quiet()
        return RUNNING

    def _timer_fired(self) -> bool:
        """True once after the timer fired; else the node stays quiet while it waits."""
        if self._fired:
            self._fired = False
            return True
        self._quiet = self._timer is not None and self._may_be_quiet()
        return False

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
