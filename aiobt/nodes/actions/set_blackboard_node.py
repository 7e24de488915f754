"""SetBlackboardNode: the ``SetBlackboard`` action (BT.CPP actions/set_blackboard_node.h)."""

from __future__ import annotations

__all__ = ("SetBlackboardNode",)

from typing import ClassVar, Final

from ...blackboard import EMPTY, is_strongly_typed, type_name
from ...convert import converter_for
from ...errors import BlackboardError
from ...ports import PortsList, bidirectional_port, blackboard_key, input_port
from ...status import NodeStatus
from ..leaf import SyncActionNode
from ._script_code import code_as_text

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

VALUE: Final = "value"
OUTPUT_KEY: Final = "output_key"


class SetBlackboardNode(SyncActionNode):
    """Writes a value into the blackboard entry named by ``output_key``.

    ``output_key`` holds the *name* of the destination (``output_key="goal"``, not
    ``"{goal}"``; ``output_key="{k}"`` uses the name stored in ``k``; ``@name`` is the root
    blackboard's entry).

    - ``value="text"`` -> the string ``"text"`` is written. A destination that does not exist
      yet is created as a **string-typed** entry, so a later ``goal := 6`` fails with a type
      error, as in BT.CPP 4.10 -> SUCCESS;
    - ``value="{src}"`` -> the value of entry ``src`` is copied; a destination that does not
      exist yet is created with the type of ``src`` -> SUCCESS. ``src`` missing -> error
      "Can't find the port referred by [value]" (the loader creates ``src`` when the tree is
      built, so from XML this happens only after an ``UnsetBlackboard``);
    - the value is empty (``src`` declared but never written) -> FAILURE, nothing written
      (a missing destination is still created, empty);
    - the destination is typed (e.g. ``int``, by a port ``num_cycles="{n}"``) and the value is
      a string -> converted with the type's converter (``"3"`` -> ``3``); failure -> error
      "Can't convert string [abc] to type [int]: ...";
    - the destination is untyped (e.g. made by a script) -> it takes the value and stays
      untyped;
    - any other type clash is the blackboard's type lock (``BlackboardError``): a number
      that fits the destination's type exactly is accepted and converted (``3`` into a
      ``float`` entry stores ``3.0``).

    Errors raised while ticking leave as a ``NodeExecutionError`` naming this node. Missing
    ports are tick-time errors, as in BT.CPP: "missing port [output_key]", "missing port
    [value]".

    Example::

        <SetBlackboard value="42" output_key="the_answer"/>
        <SetBlackboard value="{current_pose}" output_key="saved_pose"/>

    Ports:
        value (any, required): the value to write: a literal string or ``{key}`` to copy.
        output_key (any, in/out, required): the name of the entry to write.

    Halt: resets the status only; the node holds no state.

    Differs from BT.CPP: a string written into an existing *untyped* entry (e.g. one made by
    a script) is stored as the string; BT.CPP runs the entry's missing string converter and
    stores an empty value. ``value="{src}"`` whose number fits a typed destination of
    another numeric type is converted (BT.CPP raises "once declared, the type of a port
    shall not change"). ``value="{=}"`` copies the entry ``value`` (BT.CPP looks up the key
    ``"="`` and fails).
    """

    ports: ClassVar[PortsList] = (
        input_port(VALUE, description="Value to be written into the output_key"),
        bidirectional_port(
            OUTPUT_KEY,
            description="Name of the blackboard entry where the value should be written",
        ),
    )

    def tick(self) -> NodeStatus:
        config = self.config
        bb = config.blackboard
        try:
            output_key = code_as_text(self.get_input(OUTPUT_KEY))
        except BlackboardError as exc:
            raise BlackboardError(f"missing port [{OUTPUT_KEY}] ({exc})", OUTPUT_KEY) from None
        if not output_key:
            raise BlackboardError(f"port [{OUTPUT_KEY}] is empty: it must name an entry", "")
        text = config.input_ports.get(VALUE)
        if text is None:
            raise BlackboardError(f"missing port [{VALUE}]", VALUE)
        destination = bb.get_entry(output_key)
        source_key = blackboard_key(VALUE, text)
        value: object
        if source_key is not None:
            source = bb.get_entry(source_key)
            if source is None:
                raise BlackboardError(
                    f"Can't find the port referred by [{VALUE}] (entry [{source_key}])",
                    source_key,
                )
            if destination is None:
                destination = bb.create_entry(output_key, source.type, source.converter)
            value = source.value
        else:
            value = text
            if destination is None:
                destination = bb.create_entry(output_key, str, converter_for(str))
        if value is EMPTY:
            return FAILURE
        target = destination.type
        if not is_strongly_typed(target):
            # BT.CPP writes a BT::Any here: an untyped entry takes the value and stays
            # untyped, whatever the value's type (Blackboard.set would lock it to that type).
            destination.value = value
            destination.sequence_id += 1
            return SUCCESS
        if isinstance(value, str) and target is not str and destination.converter is not None:
            try:
                value = destination.converter(value)
            except (ValueError, TypeError) as exc:
                raise BlackboardError(
                    f"Can't convert string [{value}] to type [{type_name(target)}]: {exc}",
                    output_key,
                ) from None
        bb.set(output_key, value)
        return SUCCESS
