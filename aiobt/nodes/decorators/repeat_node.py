"""RepeatNode: the ``Repeat`` decorator (BT.CPP src/decorators/repeat_node.cpp)."""

from __future__ import annotations

__all__ = ("RepeatNode",)

from typing import ClassVar, Final

from ...ports import PortsList, input_port
from ...status import NodeStatus
from ._looping import LoopingDecorator

NUM_CYCLES: Final = "num_cycles"


class RepeatNode(LoopingDecorator):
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

    _continue: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _stop: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _port: ClassVar[str] = NUM_CYCLES
    _label: ClassVar[str] = "RepeatNode"
