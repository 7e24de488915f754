"""RepeatNode: the ``Repeat`` decorator (BT.CPP src/decorators/repeat_node.cpp)."""

from __future__ import annotations

__all__ = ("RepeatNode",)

from typing import ClassVar, Final

from ...errors import BlackboardError, LogicError
from ...ports import PortsList, blackboard_key, input_port
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

NUM_CYCLES: Final = "num_cycles"


class RepeatNode(DecoratorNode):
    """Ticks its child until it has succeeded ``num_cycles`` times.

    - child SUCCESS -> the count goes up and the child is reset; with cycles left, a child
      that finished in the tick that started it (it was IDLE) makes the node return RUNNING
      and wake the tree (``tick_once`` re-ticks at once, ``tick_exactly_once`` returns), a
      child that had been RUNNING is started again in the same tick; after the last cycle
      -> SUCCESS (count back to 0);
    - child FAILURE -> the child is reset, FAILURE (count back to 0);
    - child RUNNING -> RUNNING;
    - child SKIPPED -> the child is reset, SKIPPED (count back to 0);
    - child IDLE -> error "[NAME]: A children should not return IDLE";
    - ``num_cycles="-1"`` repeats forever; ``0`` or less than -1 -> SUCCESS without
      ticking the child;
    - ``num_cycles`` missing or unreadable -> error "Missing parameter [num_cycles] in
      RepeatNode" when ticked. It is read on every tick.

    Example::

        <Repeat num_cycles="3">
            <Action ID="ClapYourHandsOnce"/>
        </Repeat>

    Ports:
        num_cycles (int, required): repeat a successful child up to N times; -1 = forever.

    Halt: the count goes back to 0; the child is halted if it is RUNNING and reset.

    Differs from BT.CPP: a SKIPPED child also sets the count back to 0. The node ends
    IDLE after SKIPPED (see ``DecoratorNode``), its run is over, and the next tick starts a
    new one; BT.CPP keeps the count, and the node RUNNING, until a parent halts it.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            NUM_CYCLES,
            int,
            description="Repeat a successful child up to N times. Use -1 to create an "
            "infinite loop.",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Successful cycles in the current run. 0 between runs.
        self._count = 0
        raw = config.input_ports.get(NUM_CYCLES)
        #: `num_cycles` once read, when it is a literal (it cannot change); else None.
        self._cycles: int | None = None
        self._cycles_fixed = raw is not None and blackboard_key(NUM_CYCLES, raw) is None

    def _read_cycles(self) -> int:
        try:
            cycles: int = self.get_input(NUM_CYCLES)
        except BlackboardError:
            raise BlackboardError(
                f"Missing parameter [{NUM_CYCLES}] in RepeatNode", NUM_CYCLES
            ) from None
        if self._cycles_fixed:
            self._cycles = cycles
        return cycles

    def tick(self) -> NodeStatus:
        cycles = self._cycles
        if cycles is None:
            cycles = self._read_cycles()
        loop = self._count < cycles or cycles == -1
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        child = self.child
        while loop:
            previous = child.status
            result = child.execute_tick()
            if result is SUCCESS:
                self._count += 1
                loop = self._count < cycles or cycles == -1
                child.reset_status()  # completed: nothing to halt
                context = self._context
                if loop and previous is IDLE and context is not None:
                    # Yield between two synchronous cycles, so the tree stays interruptible.
                    context.emit_wake_up()
                    return RUNNING
            elif result is FAILURE:
                self._count = 0
                child.reset_status()  # completed: nothing to halt
                return FAILURE
            elif result is RUNNING:
                return RUNNING
            elif result is SKIPPED:
                self._count = 0  # the node ends IDLE: the run is over
                self.reset_child()
                return SKIPPED
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        self._count = 0
        return SUCCESS

    def halt(self) -> None:
        self._count = 0
        super().halt()
