"""FallbackNode: the ``Fallback`` and ``AsyncFallback`` controls
(BT.CPP src/controls/fallback_node.cpp)."""

from __future__ import annotations

__all__ = ("AsyncFallbackNode", "FallbackNode")

from typing import ClassVar

from ...status import NodeStatus
from ._sequential import SequentialNode


class FallbackNode(SequentialNode):
    """Tries its children in order until one succeeds; fails when every one of them failed.

    Not reactive: while a child is RUNNING, the children before it are not ticked again.

    - child FAILURE -> tick the next child in the same tick; after the last one, reset every
      child and return FAILURE.
    - child RUNNING -> return RUNNING; the next tick ticks the same child again.
    - child SUCCESS -> halt and reset every child, return SUCCESS; the next tick starts over at
      the first child.
    - child SKIPPED -> go on with the next child, counting it; when every child of the run was
      skipped, return SKIPPED instead of FAILURE (the count runs over all ticks of one run).
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    ``AsyncFallback`` (``AsyncFallbackNode``) differs in one point: after a child that went from
    IDLE to FAILURE within this tick, when more children remain, it asks the tree for a wake-up
    and returns RUNNING, so that a reactive parent can interrupt it between two children.

    Example::

        <Fallback>
            <DoorOpen/>
            <OpenDoor/>
            <SmashDoor/>
        </Fallback>

    Ports: none.

    Halt: halts the RUNNING child, resets every child; the next run starts at the first child
    with a zero skip count.
    """

    _continue: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _stop: ClassVar[NodeStatus] = NodeStatus.SUCCESS


class AsyncFallbackNode(FallbackNode):
    """``AsyncFallback``: a ``Fallback`` that yields after every child that failed within the
    tick that started it (see ``FallbackNode``).

    Example::

        <AsyncFallback>
            <TryPlanA/>
            <TryPlanB/>
        </AsyncFallback>

    Ports: none.

    Halt: as ``Fallback``.
    """

    asynch: ClassVar[bool] = True
