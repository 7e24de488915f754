"""TryCatchNode: the ``TryCatch`` control, a sequence with a cleanup child run on failure
(BT.CPP src/controls/try_catch_node.cpp, new in 4.9)."""

from __future__ import annotations

__all__ = ("CATCH_ON_HALT", "TryCatchNode")

from typing import ClassVar, Final

from ...errors import BlackboardError, LogicError
from ...ports import PortsList, input_port
from ...status import NodeStatus, is_active
from ..control_node import ControlNode
from ..tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

CATCH_ON_HALT: Final = "catch_on_halt"


class TryCatchNode(ControlNode):
    """Runs all children but the last as a sequence (the "try" block); when one of them fails,
    runs the last child (the "catch" block, a cleanup) and fails.

    - try child SUCCESS -> tick the next try child; after the last one, reset every child and
      return SUCCESS (the catch child is not ticked).
    - try child RUNNING -> return RUNNING; the next tick ticks the same child again.
    - try child FAILURE -> reset every child and tick the catch child in the same tick.
    - try child SKIPPED -> go on with the next try child, counting it; when every try child
      was skipped, return SKIPPED instead of SUCCESS.
    - try child IDLE -> ``LogicError`` "[NAME]: A child should not return IDLE".
    - catch child RUNNING -> return RUNNING; the next tick ticks the catch child again.
    - catch child SUCCESS / FAILURE / SKIPPED -> reset every child and return FAILURE,
      whatever the catch child returned; the next tick starts over with the first try child.

    At least two children are required (the loader refuses fewer; at tick time
    ``LogicError`` "[NAME]: TryCatch requires at least 2 children").

    Example::

        <TryCatch catch_on_halt="true">
            <OpenGripper/>
            <Grasp/>
            <MoveArmHome/>
        </TryCatch>

    Ports:
        catch_on_halt (bool, default false): when the node is halted while the try block
            runs, halt the try children and tick the catch child once (a catch child still
            RUNNING after that tick is halted too).

    Halt: (after the catch child's tick above, if ``catch_on_halt``) halts the RUNNING child,
    resets every child; the next tick starts at the first try child.
    """

    ports: ClassVar[PortsList] = (
        input_port(
            CATCH_ON_HALT,
            bool,
            False,
            "If true, execute the catch child when the node is halted during the try-block",
        ),
    )

    _forwards_quiet: ClassVar[bool] = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The try child to tick next. Invariant: 0 whenever the node is not RUNNING.
        self._index = 0
        #: Try children skipped in the current run.
        self._skipped = 0
        #: True while the catch child runs.
        self._in_catch = False

    def _quiet_source(self) -> TreeNode | None:
        children = self.children
        index = len(children) - 1 if self._in_catch else self._index
        return children[index] if index < len(children) else None

    def tick(self) -> NodeStatus:
        children = self.children
        count = len(children)
        if count < 2:
            raise LogicError(f"[{self.name}]: TryCatch requires at least 2 children")
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._skipped = 0
                self._in_catch = False
            self.set_status(RUNNING)
        if not self._in_catch:
            try_count = count - 1
            index = self._index
            while index < try_count:
                result = children[index].execute_tick()
                if result is SUCCESS:
                    index += 1
                elif result is RUNNING:
                    self._index = index
                    return RUNNING
                elif result is FAILURE:
                    self.reset_children()
                    self._index = 0
                    self._in_catch = True
                    break  # the catch child is ticked in this same tick
                elif result is SKIPPED:
                    index += 1
                    self._skipped += 1
                else:
                    self._index = index
                    raise LogicError(f"[{self.name}]: A child should not return IDLE")
            else:
                all_skipped = self._skipped == try_count
                self.reset_children()
                self._index = 0
                self._skipped = 0
                return SKIPPED if all_skipped else SUCCESS
        if children[-1].execute_tick() is RUNNING:
            return RUNNING
        self.reset_children()
        self._index = 0
        self._in_catch = False
        return FAILURE

    def halt(self) -> None:
        try:
            catch_on_halt = bool(self.get_input(CATCH_ON_HALT))
        except BlackboardError:
            catch_on_halt = False
        children = self.children
        if catch_on_halt and not self._in_catch and is_active(self.status) and len(children) >= 2:
            last = len(children) - 1
            for index in range(last):
                self.halt_child(index)
            # The catch child sees the try block's halt done: cleanups, then _onHalted.
            context = self._context
            if context is not None:
                context.flush_halts()
            if children[last].execute_tick() is RUNNING:
                self.halt_child(last)
        self._index = 0
        self._skipped = 0
        self._in_catch = False
        ControlNode.halt(self)
