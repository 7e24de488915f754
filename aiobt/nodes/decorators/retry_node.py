"""RetryNode: the ``RetryUntilSuccessful`` decorator (BT.CPP src/decorators/retry_node.cpp)."""

from __future__ import annotations

__all__ = ("RetryNode",)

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

NUM_ATTEMPTS: Final = "num_attempts"


class RetryNode(DecoratorNode):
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

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: Failed attempts in the current run. 0 between runs.
        self._tries = 0
        raw = config.input_ports.get(NUM_ATTEMPTS)
        #: `num_attempts` once read, when it is a literal (it cannot change); else None.
        self._attempts: int | None = None
        self._attempts_fixed = raw is not None and blackboard_key(NUM_ATTEMPTS, raw) is None

    def _read_attempts(self) -> int:
        try:
            attempts: int = self.get_input(NUM_ATTEMPTS)
        except BlackboardError:
            raise BlackboardError(
                f"Missing parameter [{NUM_ATTEMPTS}] in RetryNode", NUM_ATTEMPTS
            ) from None
        if self._attempts_fixed:
            self._attempts = attempts
        return attempts

    def tick(self) -> NodeStatus:
        attempts = self._attempts
        fixed = attempts is not None
        if attempts is None:
            attempts = self._read_attempts()
        loop = self._tries < attempts or attempts == -1
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        child = self.child
        while loop:
            previous = child.status
            result = child.execute_tick()
            if result is SUCCESS:
                self._tries = 0
                child.reset_status()  # completed: nothing to halt
                return SUCCESS
            if result is FAILURE:
                self._tries += 1
                if not fixed:
                    # Refreshed: a child may have changed it. A failed read keeps the value
                    # read at the start of the tick, as in BT.CPP (contextlib.suppress would
                    # cost a call on this path).
                    try:  # noqa: SIM105
                        attempts = self.get_input(NUM_ATTEMPTS)
                    except BlackboardError:
                        pass
                loop = self._tries < attempts or attempts == -1
                child.reset_status()  # completed: nothing to halt
                context = self._context
                if loop and previous is IDLE and context is not None:
                    # Yield between two synchronous attempts, so the tree stays interruptible.
                    context.emit_wake_up()
                    return RUNNING
            elif result is RUNNING:
                return RUNNING
            elif result is SKIPPED:
                self._tries = 0  # the node ends IDLE: the run is over
                self.reset_child()
                return SKIPPED
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        self._tries = 0
        return FAILURE

    def halt(self) -> None:
        self._tries = 0
        super().halt()
