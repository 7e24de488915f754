"""EntryUpdatedAction: the ``WasEntryUpdated`` action (BT.CPP actions/updated_action.h)."""

from __future__ import annotations

__all__ = ("EntryUpdatedAction",)

from typing import ClassVar, Final

from ...errors import LogicError
from ...ports import PortsList, blackboard_key, input_port
from ...status import NodeStatus
from ..leaf import SyncActionNode
from ..tree_node import NodeConfig

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

ENTRY: Final = "entry"


class EntryUpdatedAction(SyncActionNode):
    """Tells whether a blackboard entry was written since this node last looked at it.

    Every write bumps an entry's ``sequence_id``; the node remembers the last one it saw
    (0 at first).

    - the entry exists and its ``sequence_id`` differs from the one seen last -> SUCCESS
      (an entry written at least once before the first tick counts as updated);
    - it exists and was not written since -> FAILURE (also for an entry declared but never
      written: ``entry="{k}"`` creates ``k``, empty, when the tree is built);
    - it does not exist -> FAILURE;
    - no ``entry`` (or ``entry=""``) -> load error "Missing port 'entry' in NAME".

    Example::

        <Fallback>
            <WasEntryUpdated entry="{goal}"/>
            <Action ID="KeepGoing"/>
        </Fallback>

    Ports:
        entry (any, required): the entry to watch, as ``{key}`` or a bare ``key``.

    Halt: resets the status only; the last ``sequence_id`` seen is kept (as in BT.CPP), so a
    halt does not make an old write count again.

    Differs from BT.CPP: ``entry="{=}"`` watches the entry ``entry`` (BT.CPP watches the
    key ``"="``).
    """

    ports: ClassVar[PortsList] = (
        input_port(ENTRY, description="Entry to check", type_name="BT::Any"),
    )

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        text = config.input_ports.get(ENTRY)
        if not text:
            raise LogicError(f"Missing port '{ENTRY}' in {name}")
        key = blackboard_key(ENTRY, text)
        #: The key watched (braces stripped; a bare key is used as is).
        self.entry_key: str = key if key is not None else text
        #: The sequence id seen by the last tick.
        self._sequence_id = 0

    def tick(self) -> NodeStatus:
        entry = self.config.blackboard.get_entry(self.entry_key)
        if entry is None:
            return FAILURE
        current = entry.sequence_id
        previous = self._sequence_id
        self._sequence_id = current
        return SUCCESS if current != previous else FAILURE
