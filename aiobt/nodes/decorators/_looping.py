"""The algorithm shared by ``Repeat`` and ``RetryUntilSuccessful``
(BT.CPP src/decorators/repeat_node.cpp, retry_node.cpp): the same loop with SUCCESS and
FAILURE swapped."""

from __future__ import annotations

__all__ = ("LoopingDecorator",)

from typing import ClassVar

from ...errors import BlackboardError, LogicError
from ...ports import blackboard_key
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SKIPPED = NodeStatus.SKIPPED


class LoopingDecorator(DecoratorNode):
    """Ticks its child again after each ``_continue``, up to the limit read from the port
    ``_port`` (-1 = forever); a ``_stop`` child ends the run with ``_stop``, the last loop
    with ``_continue``. See ``RepeatNode`` and ``RetryNode`` for the full contract."""

    #: The child status that counts one loop, and the node's result after the last one.
    _continue: ClassVar[NodeStatus]
    #: The child status that ends the run at once and becomes the node's result.
    _stop: ClassVar[NodeStatus]
    #: The input port holding the limit.
    _port: ClassVar[str]
    #: The node's name in the missing-port error.
    _label: ClassVar[str]
    #: Read the port again after each loop (a child may have changed it).
    _refresh: ClassVar[bool] = False

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Loops in the current run. 0 between runs.
        self._count = 0
        port = self._port
        raw = config.input_ports.get(port)
        #: The limit once read, when it is a literal (it cannot change); else None.
        self._limit: int | None = None
        self._limit_fixed = raw is not None and blackboard_key(port, raw) is None

    def _read_limit(self) -> int:
        port = self._port
        try:
            limit: int = self.get_input(port)
        except BlackboardError:
            raise BlackboardError(f"Missing parameter [{port}] in {self._label}", port) from None
        if self._limit_fixed:
            self._limit = limit
        return limit

    def tick(self) -> NodeStatus:
        limit = self._limit
        # A failed re-read keeps the value read at the start of the tick, as in BT.CPP.
        refresh = self._refresh and limit is None
        if limit is None:
            limit = self._read_limit()
        proceed = self._continue
        stop = self._stop
        loop = self._count < limit or limit == -1
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        child = self.child
        while loop:
            previous = child.status
            result = child.execute_tick()
            if result is proceed:
                self._count += 1
                if refresh:
                    # contextlib.suppress would cost a call on this path.
                    try:  # noqa: SIM105
                        limit = self.get_input(self._port)
                    except BlackboardError:
                        pass
                loop = self._count < limit or limit == -1
                child.reset_status()  # completed: nothing to halt
                context = self._context
                if loop and previous is IDLE and context is not None:
                    # Yield between two synchronous loops, so the tree stays interruptible.
                    context.emit_wake_up()
                    return RUNNING
            elif result is stop:
                self._count = 0
                child.reset_status()  # completed: nothing to halt
                return stop
            elif result is RUNNING:
                return RUNNING
            elif result is SKIPPED:
                self._count = 0  # the node ends IDLE: the run is over
                self.reset_child()
                return SKIPPED
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        self._count = 0
        return proceed

    def halt(self) -> None:
        self._count = 0
        super().halt()
