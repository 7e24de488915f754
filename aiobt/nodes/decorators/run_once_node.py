"""RunOnceNode: the ``RunOnce`` decorator (BT.CPP decorators/run_once_node.h)."""

from __future__ import annotations

__all__ = ("RunOnceNode",)

from typing import ClassVar, Final

from ...errors import BlackboardError
from ...ports import PortsList, input_port
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

THEN_SKIP: Final = "then_skip"


class RunOnceNode(DecoratorNode):
    """Ticks its child until it completes once, and never again.

    Until the child has completed:

    - child SUCCESS or FAILURE -> the result is remembered, the child is reset, the result;
    - child RUNNING -> RUNNING;
    - child SKIPPED -> SKIPPED (nothing is remembered: the child runs on a later tick).

    Once the child has completed, the child is never ticked again:

    - ``then_skip="true"`` (the default) -> SKIPPED;
    - ``then_skip="false"`` -> the remembered result (the node is not RUNNING in between).

    Example::

        <Sequence>
            <RunOnce>
                <Action ID="Calibrate"/>
            </RunOnce>
            <Action ID="Work"/>
        </Sequence>

    Ports:
        then_skip (bool, default true): if true, skip after the first execution, otherwise
            return the status the child returned that one time. Read on every tick; an
            unreadable value counts as true.

    Halt: halts the child if it is RUNNING and resets it. Whether the child has completed
    is kept, by halts and by ``halt_tree()`` alike: nothing re-arms the node (as in BT.CPP).
    """

    #: While RUNNING it only ticks its RUNNING child: quiet when that child is.
    _forwards_quiet: ClassVar[bool] = True

    ports: ClassVar[PortsList] = (
        input_port(
            THEN_SKIP,
            bool,
            True,
            "If true, skip after the first execution, otherwise return the same NodeStatus "
            "returned once by the child.",
        ),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The status the child completed with; IDLE while it has not completed yet.
        self._returned: NodeStatus = IDLE

    def tick(self) -> NodeStatus:
        returned = self._returned
        if returned is not IDLE:
            try:
                skip = self.get_input(THEN_SKIP) is not False
            except BlackboardError:
                skip = True
            return SKIPPED if skip else returned
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        child = self.child
        result = child.execute_tick()
        if result is SUCCESS or result is FAILURE:
            self._returned = result
            child.reset_status()  # completed: nothing to halt
        return result

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
