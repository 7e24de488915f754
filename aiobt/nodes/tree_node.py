"""TreeNode, NodeConfig and the tick envelope (BT.CPP src/tree_node.cpp).

``execute_tick()`` is what parents call: pre-conditions, ``tick()``, post-conditions, status
update, in the order of the spec §1.3. It is synchronous; see docs/design.md for why.
"""

from __future__ import annotations

__all__ = ("Conditions", "NodeConfig", "TreeNode")

import time
from collections.abc import Callable, Iterator, Mapping
from typing import TYPE_CHECKING, Any, ClassVar

from ..blackboard import EMPTY
from ..convert import convert_from_string, number_to_string
from ..errors import BlackboardError, LogicError, NodeExecutionError, PortError, ScriptError
from ..ports import PortInfo, PortsList, blackboard_key
from ..script import CompiledScript, to_bool
from ..script.position import locate_script_error
from ..status import NodeStatus, NodeType

if TYPE_CHECKING:
    from .._context import StatusCallback, TreeContext
    from ..blackboard import Blackboard
    from ..xml.model import NodeElement

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

Script = Callable[..., object]


class Conditions:
    """The compiled pre- and post-condition scripts of one node (absent ones are ``None``)."""

    __slots__ = (
        "failure_if",
        "on_failure",
        "on_halted",
        "on_success",
        "post",
        "skip_if",
        "success_if",
        "while_",
    )

    def __init__(self) -> None:
        self.failure_if: Script | None = None
        self.success_if: Script | None = None
        self.skip_if: Script | None = None
        self.while_: Script | None = None
        self.on_success: Script | None = None
        self.on_failure: Script | None = None
        self.post: Script | None = None
        self.on_halted: Script | None = None

    def has_any(self) -> bool:
        return any(getattr(self, slot) is not None for slot in self.__slots__)


class _Literal:
    """A port value written in the XML as text, converted once when the tree was created."""

    __slots__ = ("text", "value")

    def __init__(self, text: str, value: object) -> None:
        self.text = text
        self.value = value


class NodeConfig:
    """What a node receives when it is created: its blackboard, ports, path and uid."""

    __slots__ = (
        "blackboard",
        "enums",
        "input_ports",
        "other_attributes",
        "output_ports",
        "path",
        "uid",
    )

    def __init__(
        self,
        blackboard: Blackboard,
        *,
        input_ports: Mapping[str, str] | None = None,
        output_ports: Mapping[str, str] | None = None,
        enums: Mapping[str, int] | None = None,
        path: str = "",
        uid: int = 0,
        other_attributes: Mapping[str, str] | None = None,
    ) -> None:
        self.blackboard = blackboard
        #: port name -> the text given in the XML, or the default's text.
        self.input_ports: dict[str, str] = dict(input_ports or {})
        self.output_ports: dict[str, str] = dict(output_ports or {})
        self.enums: Mapping[str, int] = enums if enums is not None else {}
        self.path = path
        self.uid = uid
        self.other_attributes: dict[str, str] = dict(other_attributes or {})


_NO_OBSERVERS: list[StatusCallback] = []


class TreeNode:
    """Base class of every node.

    Subclasses implement ``tick()`` (and ``halt()`` when they hold state). Ports are declared
    in the ``ports`` class attribute (or a ``provided_ports()`` classmethod).

    Attributes:
        name: the instance name (the XML ``name``, else the registration ID).
        full_path: the unique path in the tree, e.g. ``"sub/Sequence::3"``.
        registration_id: the ID the node was created from.
        status: the current status.
        config: a ``NodeConfig``; ``config.blackboard`` is the node's blackboard.
        uid: a number unique in the tree, in depth-first creation order starting at 1.
    """

    node_type: ClassVar[NodeType] = NodeType.UNDEFINED
    ports: ClassVar[PortsList] = ()
    #: Controls and decorators that return SKIPPED end IDLE (a deliberate difference from
    #: BT.CPP, where they stay RUNNING): their pre-conditions are evaluated again next time.
    _idle_when_skipped: ClassVar[bool] = False
    #: Nodes that, while RUNNING, tick nothing but one running child (Sequence, Inverter...):
    #: they are quiet when that child is (see ``_quiet``).
    _forwards_quiet: ClassVar[bool] = False

    def __init__(self, name: str, config: NodeConfig) -> None:
        self.name = name
        self.config = config
        self.status = IDLE
        self.full_path = config.path or name
        self.uid = config.uid
        self.registration_id: str = type(self).__name__
        #: The XML element the node was built from (None for a node built by hand): where
        #: its scripts are written, for run-time script errors.
        self._element: NodeElement | None = None
        self._conditions: Conditions | None = None
        self._observers: list[StatusCallback] = _NO_OBSERVERS
        self._context: TreeContext | None = None
        self._parent: TreeNode | None = None
        #: This node's index among its parent's children.
        self._child_index = 0
        #: Invariant: True only while RUNNING and waiting on a task or a timer, when ticking
        #: the node again would change nothing until ``_wake()`` is called. Parents with many
        #: children (Parallel) skip quiet children, so a tick costs what changed.
        self._quiet = False
        self._port_info: dict[str, PortInfo] = {p.name: p for p in self.provided_ports()}
        #: port name -> a converted literal or a blackboard key, resolved once.
        self._inputs: dict[str, _Literal | str] = {}
        self._outputs: dict[str, str | None] = {}
        self._resolve_ports()

    # -- declaration --------------------------------------------------------------------------
    @classmethod
    def provided_ports(cls) -> PortsList:
        """The ports of this node type (defaults to the ``ports`` class attribute)."""
        return cls.ports

    def _resolve_ports(self) -> None:
        config = self.config
        for port, text in config.input_ports.items():
            key = blackboard_key(port, text)
            self._inputs[port] = key if key is not None else _Literal(text, _UNCONVERTED)
        for port, text in config.output_ports.items():
            self._outputs[port] = blackboard_key(port, text)

    def set_literal(self, port: str, value: object) -> None:
        """Store the converted value of a literal input port (the builder calls this)."""
        entry = self._inputs.get(port)
        if isinstance(entry, _Literal):
            entry.value = value

    # -- the tick envelope --------------------------------------------------------------------
    def tick(self) -> NodeStatus:
        """The node's own logic. Override in subclasses."""
        raise NotImplementedError(f"{type(self).__name__}.tick() is not implemented")

    def halt(self) -> None:
        """Stop what the node is doing and reset it to IDLE. Override to release state."""
        self.reset_status()

    def execute_tick(self) -> NodeStatus:
        """Tick this node with its pre- and post-conditions; what parents call."""
        if self._conditions is not None:
            return self._execute_tick_with_conditions()
        try:
            result = self.tick()
        except NodeExecutionError:
            raise
        except Exception as exc:
            raise self._wrap(exc) from exc
        prev = self.status
        if result is not prev or result is IDLE:
            if result is SKIPPED:
                if self._idle_when_skipped and prev is not IDLE:
                    self.reset_status()
            elif result is IDLE:
                self.set_status(result)  # raises the LogicError, even when already IDLE
            else:
                # set_status inlined: this is the hottest line of the runtime.
                self.status = result
                if self._observers:
                    self._notify(prev, result)
        if result is RUNNING and self._forwards_quiet:
            child = self._quiet_source()
            self._quiet = child is not None and child._quiet
        return result

    def _wrap(self, exc: Exception) -> NodeExecutionError:
        return NodeExecutionError(self.full_path, self.registration_id, self.name, str(exc))

    def _execute_tick_with_conditions(self) -> NodeStatus:
        conditions = self._conditions
        assert conditions is not None
        result = self._check_pre_conditions(conditions)
        if result is None:
            try:
                result = self.tick()
            except NodeExecutionError:
                raise
            except Exception as exc:
                raise self._wrap(exc) from exc
        if result is SUCCESS:
            if conditions.on_success is not None:
                self._run_script(conditions.on_success, "_onSuccess")
            if conditions.post is not None:
                self._run_script(conditions.post, "_post")
        elif result is FAILURE:
            if conditions.on_failure is not None:
                self._run_script(conditions.on_failure, "_onFailure")
            if conditions.post is not None:
                self._run_script(conditions.post, "_post")
        if result is SKIPPED:
            if self._idle_when_skipped and self.status is not IDLE:
                self.reset_status()
        elif result is not self.status or result is IDLE:
            self.set_status(result)
        if result is RUNNING and self._forwards_quiet:
            child = self._quiet_source()
            self._quiet = conditions.while_ is None and child is not None and child._quiet
        return result

    def _check_pre_conditions(self, conditions: Conditions) -> NodeStatus | None:
        status = self.status
        test = self._test
        if status is IDLE:
            if conditions.failure_if is not None and test(conditions.failure_if, "_failureIf"):
                return FAILURE
            if conditions.success_if is not None and test(conditions.success_if, "_successIf"):
                return SUCCESS
            if conditions.skip_if is not None and test(conditions.skip_if, "_skipIf"):
                return SKIPPED
            if conditions.while_ is not None and not test(conditions.while_, "_while"):
                return SKIPPED
        elif (
            status is RUNNING
            and conditions.while_ is not None
            and not test(conditions.while_, "_while")
        ):
            self.halt_node()
            return SKIPPED
        return None

    def _test(self, script: Script, attribute: str) -> bool:
        """The truth of a pre-condition; an error is this node's, located at ``attribute``."""
        try:
            return to_bool(script(self.config.blackboard, self.config.enums))
        except Exception as exc:
            raise self._script_failed(exc, script, attribute) from exc

    def _run_script(self, script: Script, attribute: str | None = None) -> None:
        """Run a post-condition (or ``_onHalted``) script. With its ``attribute``, an error is
        wrapped as this node's and located there; without, it propagates as it is."""
        if attribute is None:
            script(self.config.blackboard, self.config.enums)
            return
        try:
            script(self.config.blackboard, self.config.enums)
        except Exception as exc:
            raise self._script_failed(exc, script, attribute) from exc

    def _script_failed(self, exc: Exception, script: Script, attribute: str) -> NodeExecutionError:
        """The error of a condition script, located at its attribute, as this node's.

        BT.CPP 4.10 evaluates the conditions outside the node's own ``try`` and so blames
        the parent (or nobody, at the root); the node that owns the script is the useful
        answer (docs/differences.md).
        """
        self._locate_script_error(exc, script, attribute)
        return self._wrap(exc)

    def _attribute_location(self, attribute: str, value: str | None = None) -> str:
        """``File "t.xml", line 3, <Script> code="..."``: where an attribute is written (the
        attribute alone for a node built by hand)."""
        element = self._element
        if element is not None:
            return element.attribute_location(attribute, value)
        return f'{attribute}="{value}"' if value is not None else attribute

    def _locate_script_error(
        self, exc: BaseException, script: object, attribute: str, value: str | None = None
    ) -> None:
        """Point a ``ScriptError`` at the text: the file and line of this node's element,
        the attribute, and a caret under the failing part of the script.

        For nodes that run scripts of their own (``Script``'s ``code``, ``Precondition``'s
        ``if``); other exceptions are left alone.

        Args:
            exc: the exception the script raised.
            script: the compiled script that ran (``None``: it did not get to run).
            attribute: the attribute the script was written in.
            value: the attribute's text to show; default: as written in the XML.
        """
        if not isinstance(exc, ScriptError):
            return
        compiled = script if isinstance(script, CompiledScript) else None
        if value is None and self._element is None and compiled is not None:
            value = compiled.source
        locate_script_error(exc, compiled, self._attribute_location(attribute, value))

    # -- halting ------------------------------------------------------------------------------
    def halt_node(self) -> None:
        """Halt the node (``halt()``), then run its ``_onHalted`` if it was RUNNING.

        When a task of this subtree is still finishing its cleanup, ``_onHalted`` waits for
        it: the tree runs it right after the cleanup (see ``TreeContext.defer``).
        """
        was_running = self.status is RUNNING
        self.halt()
        conditions = self._conditions
        if was_running and conditions is not None and conditions.on_halted is not None:
            script = conditions.on_halted
            context = self._context
            if context is None:
                self._run_script(script)
            else:
                context.defer(lambda: self._run_on_halted(script))

    def _run_on_halted(self, script: Script) -> None:
        self._run_script(script, "_onHalted")

    # -- status -------------------------------------------------------------------------------
    def set_status(self, status: NodeStatus) -> None:
        """Store a new status and notify the observers if it changed. IDLE is refused."""
        if status is IDLE:
            raise LogicError(
                f"Node [{self.name}]: you are not allowed to set manually the status to IDLE. "
                "If you know what you are doing (?) use reset_status() instead."
            )
        prev = self.status
        if prev is not status:
            self.status = status
            if self._observers:
                self._notify(prev, status)

    def reset_status(self) -> None:
        """Put the node back to IDLE (notifying observers if it was not IDLE)."""
        prev = self.status
        if prev is not IDLE:
            self.status = IDLE
            if self._observers:
                self._notify(prev, IDLE)

    def _notify(self, prev: NodeStatus, status: NodeStatus) -> None:
        timestamp = time.time()
        for callback in tuple(self._observers):
            callback(timestamp, self, prev, status)

    def _wake(self) -> None:
        """Something this quiet node waits for happened: make it and its quiet ancestors
        tickable again, telling each parent which child woke."""
        node: TreeNode | None = self
        while node is not None and node._quiet:
            node._quiet = False
            parent = node._parent
            if parent is not None:
                parent._child_woke(node._child_index)
            node = parent

    def _may_be_quiet(self) -> bool:
        """A RUNNING node may be quiet only without ``_while``: that one is evaluated on
        every tick, so such a node must always be ticked."""
        conditions = self._conditions
        return conditions is None or conditions.while_ is None

    def _quiet_source(self) -> TreeNode | None:
        """For ``_forwards_quiet`` nodes: the one child this RUNNING node is waiting on."""
        return None

    def _child_woke(self, index: int) -> None:
        """Called when child ``index`` stopped being quiet. Parents that skip quiet children
        record it here."""

    def emit_wake_up(self) -> None:
        """Ask the tree to tick again right away (no-op before the tree exists)."""
        if self._context is not None:
            self._context.emit_wake_up()

    # -- structure ----------------------------------------------------------------------------
    def iter_children(self) -> Iterator[TreeNode]:
        """The direct children (none for a leaf)."""
        return iter(())

    # -- ports --------------------------------------------------------------------------------
    def get_input(self, port: str, default: Any = None) -> Any:
        """Read an input port: its literal, or its blackboard entry, converted to its type.

        Raises:
            PortError: the node type does not declare ``port``.
            BlackboardError: the port refers to an entry that is missing or empty, or no
                value was given and the port has no default.
        """
        source = self._inputs.get(port)
        if source is None:
            info = self._port_info.get(port)
            if info is None:
                raise PortError(
                    f"get_input() of node '{self.full_path}' failed because the manifest "
                    f"doesn't contain the key: [{port}]"
                )
            if not info.has_default:
                raise BlackboardError(
                    f"get_input() of node '{self.full_path}' failed because neither the "
                    f"manifest nor the XML contain the key: [{port}]",
                    port,
                )
            return info.default
        if isinstance(source, _Literal):
            value = source.value
            if value is _UNCONVERTED:
                value = source.value = self._convert(port, source.text)
            return value
        entry = self.config.blackboard.get_entry(source)
        if entry is None or entry.value is EMPTY:
            raise BlackboardError(
                f"get_input() of node '{self.full_path}' failed because it was unable to find "
                f"the key [{port}] remapped to [{source}]",
                source,
            )
        value = entry.value
        info = self._port_info.get(port)
        target = info.type if info is not None else None
        if target is None or target is object:
            return value
        if isinstance(value, str) and target is not str:
            return self._convert(port, value)
        return _cast(value, target, self.full_path, port)

    def _convert(self, port: str, text: str) -> object:
        info = self._port_info.get(port)
        target = info.type if info is not None else None
        if target is None or target is str or target is object:
            return text
        try:
            return convert_from_string(text, target, self.config.enums)
        except ValueError as exc:
            raise BlackboardError(f"get_input(): {exc}", port) from None

    def set_output(self, port: str, value: object) -> None:
        """Write ``value`` to the blackboard entry an output port refers to.

        Raises:
            PortError: ``port`` is not an output port of this node, or its value is a literal.
        """
        if port not in self._outputs:
            raise PortError(
                f"set_output() of node '{self.full_path}' failed: the output ports do not "
                f"contain the key: [{port}]"
            )
        key = self._outputs[port]
        if key is None:
            raise PortError(
                f"set_output() of node '{self.full_path}' requires a blackboard pointer for "
                f"port [{port}]: use {{key}}"
            )
        self.config.blackboard.set(key, value)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.full_path!r} {self.status.name}>"


class _Unconverted:
    def __repr__(self) -> str:
        return "<unconverted>"


_UNCONVERTED: Any = _Unconverted()


def _cast(value: object, target: Any, path: str, port: str) -> object:
    """Numeric casts of blackboard values to a port's type, with BT.CPP's checks."""
    if isinstance(value, target):
        if target is int and isinstance(value, bool):
            return int(value)
        return value
    try:
        if target is float and isinstance(value, int):
            return float(value)
        if target is int and isinstance(value, float):
            if value.is_integer():
                return int(value)
            raise ValueError("Invalid floating point to integer conversion")
        if target is bool and isinstance(value, (int, float)):
            if isinstance(value, int) and value not in (0, 1):
                raise ValueError("Implicit casting to bool is not allowed")
            return bool(value)
        if isinstance(target, type) and issubclass(target, int) and isinstance(value, int):
            return target(value)
        if target is str and isinstance(value, (int, float)):
            return number_to_string(value)
    except ValueError as exc:
        raise BlackboardError(f"get_input() of node '{path}' port [{port}]: {exc}", port) from None
    # Types the port does not know how to cast (user objects) are passed through.
    return value
