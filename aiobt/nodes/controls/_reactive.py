"""The algorithm shared by ``ReactiveSequence`` and ``ReactiveFallback``
(BT.CPP src/controls/reactive_sequence.cpp, reactive_fallback.cpp): the same loop with
SUCCESS and FAILURE swapped."""

from __future__ import annotations

__all__ = ("ReactiveNode",)

from typing import ClassVar

from ...errors import LogicError
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SKIPPED = NodeStatus.SKIPPED


class ReactiveNode(ControlNode):
    """Ticks every child from the first one on every tick while they return ``_continue``;
    a child returning ``_stop`` ends the run with ``_stop``; after the last child the run
    ends with ``_continue`` (SKIPPED when every child was skipped in this tick). See
    ``ReactiveSequence`` and ``ReactiveFallback`` for the full contract."""

    #: The child status that moves on to the next child, and the node's result after the last.
    _continue: ClassVar[NodeStatus]
    #: The child status that halts and resets every child and becomes the node's result.
    _stop: ClassVar[NodeStatus]
    #: The name in the multiple-RUNNING error, and the class whose flag turns it off.
    _label: ClassVar[str]

    #: Raise when a second child returns RUNNING; each public class has its own flag.
    throw_if_multiple_running: ClassVar[bool] = False

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Index of the first child that returned RUNNING since the node started, else -1.
        self._running_child = -1

    def tick(self) -> NodeStatus:
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._running_child = -1
            self.set_status(RUNNING)
        proceed = self._continue
        stop = self._stop
        all_skipped = True
        children = self.children
        for child in children:
            result = child.execute_tick()
            if result is proceed:
                all_skipped = False
            elif result is RUNNING:
                return self._on_running(child)
            elif result is stop:
                self.reset_children()
                return stop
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
        return SKIPPED if all_skipped else proceed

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
            label = self._label
            raise LogicError(
                f"[{label}]: only a single child can return RUNNING.\n"
                f"This throw can be disabled with {label}.enable_exception(False)"
            )
        return RUNNING

    def halt(self) -> None:
        self._running_child = -1
        ControlNode.halt(self)
