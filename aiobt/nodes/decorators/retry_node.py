"""RetryNode: the ``RetryUntilSuccessful`` decorator (BT.CPP src/decorators/retry_node.cpp)."""

from __future__ import annotations

__all__ = ("RetryNode",)

from typing import ClassVar, Final

from ...ports import PortsList, input_port
from ...status import NodeStatus
from ._looping import LoopingDecorator

NUM_ATTEMPTS: Final = "num_attempts"


class RetryNode(LoopingDecorator):
    """Ticks its child until it succeeds, at most ``num_attempts`` times.

    - child SUCCESS -> the child is reset, SUCCESS (attempts back to 0);
    - child FAILURE -> the attempts go up, ``num_attempts`` is read again (a child may have
      changed it) and the child is reset; with attempts left, a child that failed in the
      tick that started it (it was IDLE) makes the node return RUNNING and wake the tree,
      a child that had been RUNNING is started again in the same tick; after the last
      attempt -> FAILURE (attempts back to 0);
    - child RUNNING -> RUNNING;
    - child SKIPPED -> the child is reset, SKIPPED (attempts back to 0);
    - child IDLE -> error "[NAME]: A children should not return IDLE";
    - ``num_attempts="-1"`` retries forever; ``0`` or less than -1 -> FAILURE without
      ticking the child;
    - ``num_attempts`` missing or unreadable -> error "Missing parameter [num_attempts] in
      RetryNode" when ticked. It is read on every tick (a failed re-read after a failure
      keeps the previous value).

    Example::

        <RetryUntilSuccessful num_attempts="3">
            <Action ID="OpenDoor"/>
        </RetryUntilSuccessful>

    Ports:
        num_attempts (int, required): execute again a failing child up to N times; -1 =
            forever.

    Halt: the attempts go back to 0; the child is halted if it is RUNNING and reset.

    Differs from BT.CPP: a SKIPPED child also sets the attempts back to 0. The node ends
    IDLE after SKIPPED (see ``DecoratorNode``), its run is over, and the next tick starts a
    new one; BT.CPP keeps the attempts, and the node RUNNING, until a parent halts it.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            NUM_ATTEMPTS,
            int,
            description="Execute again a failing child up to N times. Use -1 to create an "
            "infinite loop.",
        ),
    )

    _continue: ClassVar[NodeStatus] = NodeStatus.FAILURE
    _stop: ClassVar[NodeStatus] = NodeStatus.SUCCESS
    _port: ClassVar[str] = NUM_ATTEMPTS
    _label: ClassVar[str] = "RetryNode"
    _refresh: ClassVar[bool] = True
