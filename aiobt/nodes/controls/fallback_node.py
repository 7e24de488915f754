"""FallbackNode: the ``Fallback`` and ``AsyncFallback`` controls
(BT.CPP src/controls/fallback_node.cpp)."""

from __future__ import annotations

__all__ = ("AsyncFallbackNode", "FallbackNode")

from typing import ClassVar

from ...errors import LogicError
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


class FallbackNode(ControlNode):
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

    #: True for ``AsyncFallback``: yield (RUNNING plus a wake-up) after a synchronous failure.
    asynch: ClassVar[bool] = False

    _forwards_quiet: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The child to tick next. Invariant: 0 whenever the node is not RUNNING.
        self._index = 0
        #: Children skipped in the current run.
        self._skipped = 0

    def tick(self) -> NodeStatus:
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._skipped = 0
            self.set_status(RUNNING)
        if self.asynch:
            return self._tick_yielding()
        children = self.children
        count = len(children)
        index = self._index
        while index < count:
            result = children[index].execute_tick()
            if result is FAILURE:
                index += 1
            elif result is RUNNING:
                self._index = index
                return RUNNING
            elif result is SUCCESS:
                self._index = 0
                # reset_children(), inlined: the hot path of a Fallback that succeeds.
                for child in children:
                    child_status = child.status
                    if child_status is not IDLE:
                        if child_status is RUNNING:
                            child.halt_node()
                        child.reset_status()
                return SUCCESS
            elif result is SKIPPED:
                index += 1
                self._skipped += 1
            else:
                self._index = index
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        all_skipped = self._skipped == count
        self._index = 0
        self._skipped = 0
        # reset_children(), inlined: the hot path of a Fallback that fails.
        for child in children:
            child_status = child.status
            if child_status is not IDLE:
                if child_status is RUNNING:
                    child.halt_node()
                child.reset_status()
        return SKIPPED if all_skipped else FAILURE

    def _tick_yielding(self) -> NodeStatus:
        """The loop of ``AsyncFallback``: the same, plus the yield after a child that went
        from IDLE to FAILURE in this tick."""
        children = self.children
        count = len(children)
        index = self._index
        can_wake = self._context is not None
        while index < count:
            child = children[index]
            prev = child.status
            result = child.execute_tick()
            if result is FAILURE:
                index += 1
                if prev is IDLE and index < count and can_wake:
                    self._index = index
                    self.emit_wake_up()
                    return RUNNING
            elif result is RUNNING:
                self._index = index
                return RUNNING
            elif result is SUCCESS:
                self._index = 0
                self.reset_children()
                return SUCCESS
            elif result is SKIPPED:
                index += 1
                self._skipped += 1
            else:
                self._index = index
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        all_skipped = self._skipped == count
        self._index = 0
        self._skipped = 0
        self.reset_children()
        return SKIPPED if all_skipped else FAILURE

    def _quiet_source(self) -> TreeNode | None:
        return self.children[self._index] if self._index < len(self.children) else None

    def halt(self) -> None:
        self._index = 0
        self._skipped = 0
        ControlNode.halt(self)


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
