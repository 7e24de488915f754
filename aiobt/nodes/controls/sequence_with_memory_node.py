"""SequenceWithMemory: a sequence that resumes at the child that failed
(BT.CPP src/controls/sequence_with_memory_node.cpp)."""

from __future__ import annotations

__all__ = ("SequenceWithMemory",)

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


class SequenceWithMemory(ControlNode):
    """A sequence that remembers how far it got: after a failure or a halt it resumes at the
    child that had not finished, without ticking the children that already succeeded.

    - child SUCCESS -> go on with the next child. When that child went from IDLE to SUCCESS
      within this tick and more children remain, ask the tree for a wake-up and return RUNNING
      (it always yields, like ``AsyncSequence``). After the last child, reset every child and
      return SUCCESS; the next run starts at the first child.
    - child RUNNING -> return RUNNING; the next tick ticks the same child again.
    - child FAILURE -> halt and reset that child and the ones after it, return FAILURE; the
      next tick resumes at the failed child (the earlier ones keep their SUCCESS status).
    - child SKIPPED -> go on with the next child, counting it; when every child of the run was
      skipped, return SKIPPED instead of SUCCESS.
    - child IDLE -> ``LogicError`` "[NAME]: A children should not return IDLE".

    Example::

        <SequenceWithMemory>
            <GoTo goal="A"/>
            <GoTo goal="B"/>
            <GoTo goal="C"/>
        </SequenceWithMemory>

    Ports: none.

    Halt: halts the RUNNING child and resets every child, but keeps the position: the next
    tick resumes at the child that was interrupted. Only a completed run goes back to the first
    child.
    """

    _forwards_quiet: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The child to tick next; survives failures and halts, 0 after a completed run.
        self._index = 0
        #: Children skipped since the node last started from IDLE.
        self._skipped = 0

    def _quiet_source(self) -> TreeNode | None:
        return self.children[self._index] if self._index < len(self.children) else None

    def tick(self) -> NodeStatus:
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._skipped = 0
            self.set_status(RUNNING)
        children = self.children
        count = len(children)
        index = self._index
        can_wake = self._context is not None
        while index < count:
            child = children[index]
            prev = child.status
            result = child.execute_tick()
            if result is SUCCESS:
                # Stored at each step: the position must survive an exception and the halt
                # that follows it, as BT.CPP's member does.
                index += 1
                self._index = index
                if can_wake and prev is IDLE and index < count:
                    self.emit_wake_up()
                    return RUNNING
            elif result is RUNNING:
                return RUNNING
            elif result is FAILURE:
                self.halt_children(index)
                return FAILURE
            elif result is SKIPPED:
                index += 1
                self._index = index
                self._skipped += 1
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        all_skipped = self._skipped == count
        self._index = 0
        self._skipped = 0
        self.reset_children()
        return SKIPPED if all_skipped else SUCCESS
