"""SetBlackboardNode: the ``SetBlackboard`` action (BT.CPP actions/set_blackboard_node.h)."""

from __future__ import annotations

__all__ = ("SetBlackboardNode",)

import typing
from typing import ClassVar, Final

from ...blackboard import EMPTY, Entry, is_strongly_typed, type_name
from ...convert import convert_from_string, converter_for
from ...errors import BlackboardError
from ...ports import PortsList, bidirectional_port, blackboard_key, input_port
from ...status import NodeStatus
from ..leaf import SyncActionNode
from ._script_code import code_as_text

SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE

VALUE: Final = "value"
OUTPUT_KEY: Final = "output_key"


def _effective_type(entry: Entry) -> object:
    """The type a write into ``entry`` must have: the declared one; for an untyped entry the
    type of the value it holds; None (anything goes) for an untyped entry that is empty or
    holds a string (strings stay untyped, as ``Blackboard.set`` keeps them)."""
    if is_strongly_typed(entry.type):
        return entry.type
    current = entry.value
    if current is EMPTY or isinstance(current, str):
        return None
    return type(current)


class SetBlackboardNode(SyncActionNode):
    """Writes a value into the blackboard entry named by ``output_key``.

    ``output_key`` holds the *name* of the destination (``output_key="goal"``, not
    ``"{goal}"``; ``output_key="{k}"`` uses the name stored in ``k``; ``@name`` is the root
    blackboard's entry).

    The value:

    - ``value="text"`` -> the string ``"text"``. A destination that does not exist yet is
      created as a **string-typed** entry, so a later ``goal := 6`` fails with a type error,
      as in BT.CPP 4.10;
    - ``value="{src}"`` -> the value of entry ``src``; a destination that does not exist yet
      is created with the type of ``src``. ``src`` missing -> error "Can't find the port
      referred by [value]" (the loader creates ``src`` when the tree is built, so from XML
      this happens only after an ``UnsetBlackboard``);
    - empty (``src`` declared but never written) -> FAILURE, nothing written (a missing
      destination is still created, empty).

    The destination's type decides what is written. That type is the entry's declared type
    (``int`` for an entry made by a port ``num_cycles="{n}"``); for an untyped entry (made
    by a script, ``n := 1``) the type of the value it holds, unless that is a string:

    - a string value into a destination of another type is converted with that type's
      converter (``"42"`` -> ``42``); failure -> error "Can't convert string [abc] to type
      [int]: ...";
    - a value of another type is an error, as in BT.CPP: "Blackboard::set(x): once declared,
      the type of a port shall not change. Previously declared type [float], current type
      [int]";
    - an untyped destination that is empty or holds a string takes the value as it is and
      stays untyped.

    -> SUCCESS. Errors raised while ticking leave as a ``NodeExecutionError`` naming this
    node. Missing ports are tick-time errors, as in BT.CPP: "missing port [output_key]",
    "missing port [value]".

    Example::

        <SetBlackboard value="42" output_key="the_answer"/>
        <SetBlackboard value="{current_pose}" output_key="saved_pose"/>

    Ports:
        value (any, required): the value to write: a literal string or ``{key}`` to copy.
        output_key (any, in/out, required): the name of the entry to write.

    Halt: resets the status only; the node holds no state.

    Differs from BT.CPP: into an *untyped* entry BT.CPP runs the entry's missing string
    converter and stores an empty value; aiobt converts a string to the type of the value
    the entry holds (``n := 1`` then ``value="42"`` gives 42), or stores the string when the
    entry is empty or holds a string. ``value="{=}"`` copies the entry ``value`` (BT.CPP
    looks up the key ``"="`` and fails).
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
        typed = is_strongly_typed(destination.type)
        target = _effective_type(destination)
        if target is not None:
            value = self._as_type(output_key, destination, target, value)
        if typed:
            bb.set(output_key, value)
        else:
            # BT.CPP writes a BT::Any here: an untyped entry stays untyped (Blackboard.set
            # would lock it to the value's type).
            destination.value = value
            destination.sequence_id += 1
        return SUCCESS

    def _as_type(self, key: str, destination: Entry, target: object, value: object) -> object:
        """``value`` as the destination's type ``target``: a string is converted, a value of
        another type refused."""
        if isinstance(value, str) and target is not str:
            converter = destination.converter if is_strongly_typed(destination.type) else None
            try:
                if converter is not None:
                    return converter(value)
                return convert_from_string(value, target, self.config.enums)
            except (ValueError, TypeError) as exc:
                raise BlackboardError(
                    f"Can't convert string [{value}] to type [{type_name(target)}]: {exc}", key
                ) from None
        if type(value) is not (typing.get_origin(target) or target):
            raise BlackboardError(
                f"Blackboard::set({key}): once declared, the type of a port shall not change. "
                f"Previously declared type [{type_name(target)}], current type "
                f"[{type_name(type(value))}]",
                key,
            )
        return value
