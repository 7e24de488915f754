"""SequenceNode: the ``Sequence`` and ``AsyncSequence`` controls
(BT.CPP src/controls/sequence_node.cpp)."""

from __future__ import annotations

__all__ = ("AsyncSequenceNode", "SequenceNode")

from typing import ClassVar

from ...status import NodeStatus
from ._sequential import SequentialNode


class SequenceNode(SequentialNode):
    """Ticks its children in order and succeeds when every one of them succeeded.

    Not reactive: while a child is RUNNING, the children before it are not ticked again.

    - child SUCCESS -> tick the next child in the same tick; after the last one, reset every
      child and return SUCCESS.
    - child RUNNING -> return RUNNING; the next tick ticks the same child again.
    - child FAILURE -> halt and reset every child, return FAILURE; the next tick starts over at
      the first child.
    - child SKIPPED -> go on with the next child, counting it; when every child of the run was
      skipped, return SKIPPED instead of SUCCESS (the count runs over all ticks of one run).
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    ``AsyncSequence`` (``AsyncSequenceNode``) differs in one point: after a child that went from
    IDLE to SUCCESS within this tick, when more children remain, it asks the tree for a wake-up
    and returns RUNNING, so a reactive parent can interrupt it between two children
    (``tick_once`` re-ticks at once, ``tick_exactly_once`` returns RUNNING). A child that had
    been RUNNING and now succeeds does not cause a yield.

    Example::

        <Sequence>
            <OpenDoor/>
            <EnterRoom/>
            <CloseDoor/>
        </Sequence>

    Ports: none.

    Halt: halts the RUNNING child, resets every child; the next run starts at the first child
    with a zero skip count.
    """

    _continue: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _stop: ClassVar[NodeStatus] = NodeStatus.FAILURE


class AsyncSequenceNode(SequenceNode):
    """``AsyncSequence``: a ``Sequence`` that yields after every child that succeeded within
    the tick that started it (see ``SequenceNode``).

    Example::

        <ReactiveSequence>
            <BatteryOK/>
            <AsyncSequence>
                <Step1/>
                <Step2/>
            </AsyncSequence>
        </ReactiveSequence>

    Ports: none.

    Halt: as ``Sequence``.
    """

    asynch: ClassVar[bool] = True
