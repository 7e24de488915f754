"""IfThenElseNode: the ``IfThenElse`` control (BT.CPP src/controls/if_then_else_node.cpp)."""

from __future__ import annotations

__all__ = ("IfThenElseNode",)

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


class IfThenElseNode(ControlNode):
    """Ticks the first child (the condition), then the second ("then") or third ("else").

    Not reactive: once a branch is chosen, the condition is not ticked again until the node
    completes.

    - condition SUCCESS -> tick the "then" child in the same tick.
    - condition FAILURE -> tick the "else" child in the same tick; with only two children,
      reset the children and return FAILURE.
    - condition RUNNING -> return RUNNING; the condition is ticked again next time.
    - condition SKIPPED (or IDLE) -> ``LogicError`` "Something unexpected happened in
      IfThenElseNode".
    - branch RUNNING -> return RUNNING; the next tick ticks the branch again.
    - branch SUCCESS / FAILURE / SKIPPED -> reset every child and return the branch's result.

    Two or three children are required, checked at the first tick: ``LogicError``
    "IfThenElseNode must have either 2 or 3 children".

    Example::

        <IfThenElse>
            <IsDoorOpen/>
            <PassThrough/>
            <OpenDoor/>
        </IfThenElse>

    Ports: none.

    Halt: halts the RUNNING child, resets every child; the next tick starts at the condition.

    Differs from BT.CPP: with two children and a failing condition, BT.CPP leaves the
    condition child in its FAILURE status, so on the next start a stateful condition returns
    that stored FAILURE without being ticked and its pre-conditions are not evaluated. aiobt
    resets it, so it is ticked afresh.
    """

    _forwards_quiet: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: 0 while the condition decides, else the index of the chosen branch (1 or 2).
        self._branch = 0

    def _quiet_source(self) -> TreeNode | None:
        # The condition while it runs, then the chosen branch.
        return self.children[self._branch] if self._branch < len(self.children) else None

    def tick(self) -> NodeStatus:
        children = self.children
        count = len(children)
        if count != 2 and count != 3:
            raise LogicError("IfThenElseNode must have either 2 or 3 children")
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        branch = self._branch
        if branch == 0:
            condition = children[0].execute_tick()
            if condition is RUNNING:
                return RUNNING
            if condition is SUCCESS:
                branch = self._branch = 1
            elif condition is FAILURE:
                if count == 3:
                    branch = self._branch = 2
                else:
                    # Differs from BT.CPP, which leaves the condition child FAILURE here.
                    self.reset_children()
                    return FAILURE
        if branch > 0:
            result = children[branch].execute_tick()
            if result is RUNNING:
                return RUNNING
            self.reset_children()
            self._branch = 0
            return result
        raise LogicError("Something unexpected happened in IfThenElseNode")

    def halt(self) -> None:
        self._branch = 0
        ControlNode.halt(self)
