"""WhileDoElseNode: the ``WhileDoElse`` control (BT.CPP src/controls/while_do_else_node.cpp)."""

from __future__ import annotations

__all__ = ("WhileDoElseNode",)

from ...errors import LogicError
from ...status import NodeStatus
from ..control_node import ControlNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


class WhileDoElseNode(ControlNode):
    """The reactive IfThenElse: ticks the first child (the condition) on every tick, then the
    second ("do") or third ("else") child; when the condition changes, the branch that was
    RUNNING is halted before the other one is ticked.

    - condition SUCCESS -> halt the "else" child, tick the "do" child.
    - condition FAILURE -> halt the "do" child, tick the "else" child; with only two
      children, reset the children and return FAILURE.
    - condition RUNNING -> return RUNNING (the branches are left as they are).
    - condition SKIPPED -> the node has no result: the children are reset and the status
      update refuses IDLE with ``LogicError`` "Node [NAME]: you are not allowed to set
      manually the status to IDLE ..." (as in BT.CPP).
    - branch RUNNING -> return RUNNING.
    - branch SUCCESS / FAILURE / SKIPPED -> reset every child and return the branch's result.

    Two or three children are required, checked at the first tick: ``LogicError``
    "WhileDoElseNode must have either 2 or 3 children".

    Example::

        <WhileDoElse>
            <IsBatteryLow/>
            <GoCharge/>
            <Patrol/>
        </WhileDoElse>

    Ports: none.

    Halt: halts the RUNNING child and resets every child.
    """

    def tick(self) -> NodeStatus:
        children = self.children
        count = len(children)
        if count != 2 and count != 3:
            raise LogicError("WhileDoElseNode must have either 2 or 3 children")
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        condition = children[0].execute_tick()
        if condition is RUNNING:
            return RUNNING
        # Stays IDLE when the condition was skipped: returning IDLE makes the tick envelope
        # refuse it, which is how BT.CPP reports a skipped condition.
        result = IDLE
        if condition is SUCCESS:
            if count == 3:
                self.halt_child(2)
            result = children[1].execute_tick()
        elif condition is FAILURE:
            if count == 3:
                self.halt_child(1)
                result = children[2].execute_tick()
            else:
                result = FAILURE
        if result is RUNNING:
            return RUNNING
        self.reset_children()
        return result
