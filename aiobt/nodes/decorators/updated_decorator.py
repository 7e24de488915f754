"""EntryUpdatedDecorator: the ``SkipUnlessUpdated`` and ``WaitValueUpdate`` decorators
(BT.CPP src/decorators/updated_decorator.cpp)."""

from __future__ import annotations

__all__ = ("EntryUpdatedDecorator", "SkipUnlessUpdatedNode", "WaitValueUpdateNode")

from typing import ClassVar, Final

from ...errors import LogicError
from ...ports import PortsList, blackboard_key, input_port
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import NodeConfig, TreeNode

RUNNING = NodeStatus.RUNNING
SKIPPED = NodeStatus.SKIPPED

ENTRY: Final = "entry"


class EntryUpdatedDecorator(DecoratorNode):
    """Ticks its child only if a blackboard entry was written since the last check.

    Every write bumps an entry's ``sequence_id``; the node remembers the last one it saw
    (0 at first, so an entry written at least once before the first check counts as
    updated, and one declared but never written does not).

    - child RUNNING (from an earlier tick) -> the child is ticked again without checking
      the entry, and its status is returned;
    - the entry was written since the last check -> the child is ticked, its status is
      returned (a completed child is reset);
    - it was not, or it does not exist -> ``if_not_updated`` without ticking the child:
      SKIPPED for ``SkipUnlessUpdated``, RUNNING for ``WaitValueUpdate``;
    - no ``entry`` (or ``entry=""``) -> load error "Missing port 'entry' in NAME".

    Example::

        <SkipUnlessUpdated entry="{goal}">
            <Action ID="PlanPath" goal="{goal}"/>
        </SkipUnlessUpdated>

    Ports:
        entry (any, required): the entry to check, as ``{key}`` or a bare ``key``.

    Halt: halts the child if it is RUNNING and resets it (the BT.CPP 4.9 fix); the last
    ``sequence_id`` seen is kept, so a halt does not make an old write count again.

    Differs from BT.CPP: ``entry="{=}"`` checks the entry ``entry`` (BT.CPP: the key "=").
    """

    #: While RUNNING it only ticks its RUNNING child: quiet when that child is.
    _forwards_quiet: ClassVar[bool] = True

    ports: ClassVar[PortsList] = (
        input_port(ENTRY, description="Entry to check", type_name="BT::Any"),
    )
    #: What a tick returns when the entry was not updated.
    if_not_updated: ClassVar[NodeStatus] = SKIPPED

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        text = config.input_ports.get(ENTRY)
        if not text:
            raise LogicError(f"Missing port '{ENTRY}' in {name}")
        key = blackboard_key(ENTRY, text)
        #: The key checked (braces stripped; a bare key is used as is).
        self.entry_key: str = key if key is not None else text
        #: The sequence id seen by the last check.
        self._sequence_id = 0
        #: The child returned RUNNING: keep ticking it without checking the entry.
        self._still_running = False

    def tick(self) -> NodeStatus:
        if not self._still_running:
            entry = self.config.blackboard.get_entry(self.entry_key)
            if entry is None:
                return self.if_not_updated
            current = entry.sequence_id
            previous = self._sequence_id
            self._sequence_id = current
            if current == previous:
                return self.if_not_updated
        result = self.child.execute_tick()
        self._still_running = result is RUNNING
        return result

    def halt(self) -> None:
        self._still_running = False
        super().halt()

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None


class SkipUnlessUpdatedNode(EntryUpdatedDecorator):
    """``SkipUnlessUpdated``: an :class:`EntryUpdatedDecorator` that returns SKIPPED when
    the entry was not updated."""

    if_not_updated = SKIPPED


class WaitValueUpdateNode(EntryUpdatedDecorator):
    """``WaitValueUpdate``: an :class:`EntryUpdatedDecorator` that returns RUNNING (waits)
    when the entry was not updated. A write from outside a tick (``bb.set`` in another
    task) wakes the tree, so ``tree.run()`` ticks again at once."""

    if_not_updated = RUNNING
