"""TreeNode, NodeConfig and the tick envelope (BT.CPP src/tree_node.cpp).

``execute_tick()`` is what parents call: pre-conditions, ``tick()``, post-conditions, status
update, in the order of the spec §1.3. It is synchronous; see docs/design.md for why.
"""

from __future__ import annotations

__all__ = ("Conditions", "NodeConfig", "SharedConditions", "TreeNode")

import functools
import weakref
from collections.abc import Callable, Iterator, Mapping
from time import perf_counter
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from ..blackboard import EMPTY
from ..convert import INT64_MAX, INT64_MIN, cast_value, convert_from_string
from ..errors import BlackboardError, LogicError, NodeExecutionError, PortError, ScriptError
from ..ports import PortInfo, PortsList, blackboard_key
from ..script import CompiledScript, to_bool
from ..script.position import locate_script_error
from ..status import NodeStatus, NodeType

if TYPE_CHECKING:
    from .._context import TreeContext
    from ..blackboard import Blackboard
    from ..xml.model import NodeElement

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED

Script = Callable[..., object]
#: BT.CPP's ``PreTickCallback``: ``fn(node)``; SUCCESS or FAILURE replaces the tick.
PreTickCallback = Callable[["TreeNode"], "NodeStatus | None"]
#: BT.CPP's ``PostTickCallback``: ``fn(node, status)``; SUCCESS or FAILURE replaces it.
PostTickCallback = Callable[["TreeNode", "NodeStatus"], "NodeStatus | None"]
#: BT.CPP's ``TickMonitorCallback``: ``fn(node, status, seconds the tick() took)``.
TickMonitorCallback = Callable[["TreeNode", "NodeStatus", float], None]


class Conditions:
    """The compiled pre- and post-condition scripts of one node (absent ones are ``None``),
    and the tick callbacks set on it (``TreeNode.set_pre_tick_function``...)."""

    __slots__ = (
        "failure_if",
        "on_failure",
        "on_halted",
        "on_success",
        "post",
        "post_tick",
        "pre_tick",
        "skip_if",
        "success_if",
        "tick_monitor",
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
        self.pre_tick: PreTickCallback | None = None
        self.post_tick: PostTickCallback | None = None
        self.tick_monitor: TickMonitorCallback | None = None

    def has_any(self) -> bool:
        return any(getattr(self, slot) is not None for slot in Conditions.__slots__)

    def copy(self) -> Conditions:
        """A copy of its own (a node's, for its tick callbacks)."""
        conditions = Conditions()
        for slot in Conditions.__slots__:
            setattr(conditions, slot, getattr(self, slot))
        return conditions

    @property
    def ticked_always(self) -> bool:
        """A RUNNING node with these is never quiet: ``_while`` is evaluated, and the tick
        callbacks are called, on every tick."""
        return self.while_ is not None or self.pre_tick is not None or self.post_tick is not None


class SharedConditions(Conditions):
    """The pre- and post-condition scripts of one node of a tree plan, shared by the trees
    made from it (scripts are immutable); a node copies them before a tick callback is set
    on it (``TreeNode._callbacks``)."""

    __slots__ = ()


class _Literal:
    """A port value written in the XML as text, converted once when the tree was created."""

    __slots__ = ("text", "value")

    def __init__(self, text: str, value: object) -> None:
        self.text = text
        self.value = value


#: What ``TreeNode.__init__`` derives from a config's ports (the node class it was derived
#: for, ``_port_info``, ``_inputs``, ``_outputs``): computed once per node of a tree plan and
#: shared by every tree created from it (see ``NodeConfig.shared``).
ResolvedPorts = tuple[type, dict[str, PortInfo], dict[str, "_Literal | str"], dict[str, str | None]]


class NodeConfig:
    """What a node receives when it is created: its blackboard, ports, path and uid.

    The trees created from one plan (``create_tree()`` of a tree created before) share the
    port dicts of their nodes' configs: read them, do not change them.
    """

    __slots__ = (
        "blackboard",
        "conditions",
        "enums",
        "input_ports",
        "manifest_ports",
        "other_attributes",
        "output_ports",
        "path",
        "resolved_ports",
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
        manifest_ports: PortsList | None = None,
        conditions: Mapping[str, str] | None = None,
    ) -> None:
        self.blackboard = blackboard
        #: port name -> the text given in the XML, or the default's text.
        self.input_ports: dict[str, str] = dict(input_ports or {})
        self.output_ports: dict[str, str] = dict(output_ports or {})
        self.enums: Mapping[str, int] = enums if enums is not None else {}
        self.path = path
        self.uid = uid
        self.other_attributes: dict[str, str] = dict(other_attributes or {})
        #: The ports the node type was registered with (BT.CPP ``config.manifest``): they
        #: win over the class's ``provided_ports()``, so a function registered with
        #: ``register_simple_action(..., ports=[...])`` or a class registered with other
        #: ports reads its ports with their types and defaults. None: the class's ports.
        self.manifest_ports: PortsList | None = manifest_ports
        #: The pre- and post-condition scripts as written: attribute (``_skipIf``) -> code.
        self.conditions: dict[str, str] = dict(conditions or {})
        #: The ports as a node of the plan resolved them (None: resolve them).
        self.resolved_ports: ResolvedPorts | None = None

    @classmethod
    def shared(
        cls,
        blackboard: Blackboard,
        input_ports: dict[str, str],
        output_ports: dict[str, str],
        enums: Mapping[str, int],
        path: str,
        uid: int,
        other_attributes: dict[str, str],
        manifest_ports: PortsList | None,
        conditions: dict[str, str],
        resolved_ports: ResolvedPorts | None,
    ) -> NodeConfig:
        """A config holding the given dicts themselves, not copies: for the trees created
        from one plan, which share them."""
        config = cls.__new__(cls)
        config.blackboard = blackboard
        config.input_ports = input_ports
        config.output_ports = output_ports
        config.enums = enums
        config.path = path
        config.uid = uid
        config.other_attributes = other_attributes
        config.manifest_ports = manifest_ports
        config.conditions = conditions
        config.resolved_ports = resolved_ports
        return config


class _Sink(Protocol):
    def append(self, item: TreeNode | NodeStatus, /) -> None: ...


class _Trace(Protocol):
    """What an observed node records its changes into (aiobt/observers/_recorder.py)."""

    sink: _Sink


#: ``get_input()`` without a default.
_NO_VALUE: Any = object()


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
    #: Nodes for which RUNNING is an error (SyncActionNode): checked here, after the status
    #: is stored, rather than in an override of ``execute_tick`` (one frame less per leaf).
    _refuses_running: ClassVar[bool] = False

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
        #: The tree's recorder while anything observes the tree, else None: a change is
        #: recorded as ``node, prev, status`` appended to its sink (observers/_recorder.py).
        self._trace: _Trace | None = None
        self._context: TreeContext | None = None
        #: A weak reference to the parent (None for a root): the parent holds its children,
        #: and a strong link back would make every tree a reference cycle, left for the
        #: garbage collector to free once dropped. See ``_parent_node()``.
        self._parent: weakref.ref[TreeNode] | None = None
        #: This node's index among its parent's children.
        self._child_index = 0
        #: Invariant: True only while RUNNING and waiting on a task or a timer, when ticking
        #: the node again would change nothing until ``_wake()`` is called. Parents with many
        #: children (Parallel) skip quiet children, so a tick costs what changed.
        self._quiet = False
        resolved = config.resolved_ports
        if resolved is not None and resolved[0] is type(self):
            # A node of a tree plan: the ports were resolved when the plan was made, and
            # are only read (a literal's lazy conversion gives every tree the same value).
            self._port_info: dict[str, PortInfo] = resolved[1]
            #: port name -> a converted literal or a blackboard key, resolved once.
            self._inputs: dict[str, _Literal | str] = resolved[2]
            self._outputs: dict[str, str | None] = resolved[3]
            return
        declared = config.manifest_ports
        if declared is None:
            declared = self.provided_ports()
        self._port_info = {p.name: p for p in declared}
        self._inputs = {}
        self._outputs = {}
        self._resolve_ports()

    def _resolved_ports(self) -> ResolvedPorts:
        """What a tree plan shares with the later instances of this node (see NodeConfig)."""
        return (type(self), self._port_info, self._inputs, self._outputs)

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
                self._notify_skipped()
            elif result is IDLE:
                self.set_status(result)  # raises the LogicError, even when already IDLE
            else:
                # set_status inlined: this is the hottest line of the runtime.
                self.status = result
                trace = self._trace
                if trace is not None:  # three C-level appends when only batch loggers observe
                    sink = trace.sink
                    sink.append(self)
                    sink.append(prev)
                    sink.append(result)
        if result is RUNNING:
            if self._forwards_quiet:
                child = self._quiet_source()
                self._quiet = child is not None and child._quiet
            elif self._refuses_running:
                raise self._running_refused()
        return result

    def _running_refused(self) -> LogicError:
        return LogicError(f"SyncActionNode MUST never return RUNNING (node '{self.full_path}')")

    def _wrap(self, exc: Exception) -> NodeExecutionError:
        return NodeExecutionError(self.full_path, self.registration_id, self.name, str(exc))

    def _execute_tick_with_conditions(self) -> NodeStatus:
        conditions = self._conditions
        assert conditions is not None
        status = self.status
        result: NodeStatus | None = None
        # The pre-conditions in the order of the spec §1.3, tested here rather than in a
        # method of their own: a call less on every tick of a node that has them.
        if status is IDLE:
            test = self._test
            if conditions.failure_if is not None and test(conditions.failure_if, "_failureIf"):
                result = FAILURE
            elif conditions.success_if is not None and test(conditions.success_if, "_successIf"):
                result = SUCCESS
            elif (conditions.skip_if is not None and test(conditions.skip_if, "_skipIf")) or (
                conditions.while_ is not None and not test(conditions.while_, "_while")
            ):
                result = SKIPPED
        elif (
            status is RUNNING
            and conditions.while_ is not None
            and not self._test(conditions.while_, "_while")
        ):
            self.halt_node()
            result = SKIPPED
        if result is None:
            pre_tick = conditions.pre_tick
            if pre_tick is not None and status is not SUCCESS and status is not FAILURE:
                override = pre_tick(self)
                if override is SUCCESS or override is FAILURE:
                    result = override  # the real tick() is not called
        if result is None:
            monitor = conditions.tick_monitor
            started = perf_counter() if monitor is not None else 0.0
            try:
                result = self.tick()
            except NodeExecutionError:
                raise
            except Exception as exc:
                raise self._wrap(exc) from exc
            if monitor is not None:
                monitor(self, result, perf_counter() - started)
        if result is SUCCESS or result is FAILURE:
            post = conditions.post
            if result is SUCCESS:
                script, attribute = conditions.on_success, "_onSuccess"
            else:
                script, attribute = conditions.on_failure, "_onFailure"
            if script is not None or post is not None:
                # The scripts called here, not through _run_script: one call less each.
                config = self.config
                try:
                    if script is not None:
                        script(config.blackboard, config.enums)
                    if post is not None:
                        script, attribute = post, "_post"
                        post(config.blackboard, config.enums)
                except Exception as exc:
                    assert script is not None
                    raise self._script_failed(exc, script, attribute) from exc
        post_tick = conditions.post_tick
        if post_tick is not None:
            override = post_tick(self, result)
            if override is SUCCESS or override is FAILURE:
                result = override
        if result is SKIPPED:
            self._notify_skipped()
        elif result is IDLE:
            self.set_status(result)  # raises the LogicError
        elif result is not self.status:
            # set_status inlined (a call less), as in execute_tick.
            prev = self.status
            self.status = result
            if self._trace is not None:
                self._notify(prev, result)
        if result is RUNNING:
            if self._forwards_quiet:
                child = self._quiet_source()
                self._quiet = not conditions.ticked_always and child is not None and child._quiet
            elif self._refuses_running:
                raise self._running_refused()
        return result

    def _notify_skipped(self) -> None:
        """The node returned SKIPPED: it is IDLE after the tick (controls and decorators go
        back to it), and SKIPPED is never stored. Observers see ``IDLE -> SKIPPED -> IDLE``
        (BT.CPP notifies nothing, see docs/differences.md); a leaf that stays RUNNING
        notifies nothing."""
        if self._idle_when_skipped and self.status is not IDLE:
            self.reset_status()
        if self._trace is not None and self.status is IDLE:
            self._notify(IDLE, SKIPPED)
            self._notify(SKIPPED, IDLE)

    def _test(self, script: Script, attribute: str) -> bool:
        """The truth of a pre-condition; an error is this node's, located at ``attribute``."""
        config = self.config
        try:
            value = script(config.blackboard, config.enums)
            # to_bool's first case inline: a comparison or a logic operator gives 1.0 / 0.0.
            if type(value) is float and value >= 0.0:
                return value != 0.0
            return to_bool(value)
        except Exception as exc:
            raise self._script_failed(exc, script, attribute) from exc

    def _run_script(self, script: Script, attribute: str | None = None) -> None:
        """Run an ``_onHalted`` script (the post-conditions are called inline). With its
        ``attribute``, an error is wrapped as this node's and located there; without, it
        propagates as it is."""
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

        Inside a tree this is one halt (``TreeContext.hold_halts``): the tasks it cancels
        are awaited, within the halt timeout, before it returns, and an ``_onHalted`` that
        comes after a cancelled task runs after that task's cleanup. A ``halt()`` that
        raises does not stop the others: the first error is raised at the end.
        """
        context = self._context
        was_running = self.status is RUNNING
        conditions = self._conditions
        script = conditions.on_halted if conditions is not None and was_running else None
        if context is None:
            self.halt()
            if script is not None:
                self._run_on_halted(script)
            return
        context.hold_halts()
        try:
            try:
                self.halt()
            except Exception as exc:
                context.halt_failed(self, exc)
                self.reset_status()
            if script is not None:
                context.after_halts(functools.partial(self._run_on_halted, script))
        finally:
            context.release_halts()

    def _run_on_halted(self, script: Script) -> None:
        self._run_script(script, "_onHalted")

    def _hold_halts(self) -> None:
        """Start one halt of several children (see ``halt_node``)."""
        context = self._context
        if context is not None:
            context.hold_halts()

    def _release_halts(self) -> None:
        context = self._context
        if context is not None:
            context.release_halts()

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
            trace = self._trace
            if trace is not None:
                sink = trace.sink
                sink.append(self)
                sink.append(prev)
                sink.append(status)

    def reset_status(self) -> None:
        """Put the node back to IDLE (notifying observers if it was not IDLE)."""
        prev = self.status
        if prev is not IDLE:
            self.status = IDLE
            trace = self._trace
            if trace is not None:
                sink = trace.sink
                sink.append(self)
                sink.append(prev)
                sink.append(IDLE)

    def _notify(self, prev: NodeStatus, status: NodeStatus) -> None:
        """Record the change ``prev -> status`` for the tree's observers (set_status and
        reset_status do it inline). The recorder timestamps it and calls the callbacks."""
        trace = self._trace
        if trace is not None:
            sink = trace.sink
            sink.append(self)
            sink.append(prev)
            sink.append(status)

    def _wake(self) -> None:
        """Something this quiet node waits for happened: make it and its quiet ancestors
        tickable again, telling each parent which child woke.

        While a tick waits (for a halted task's cleanup) the tree must not change under it:
        the wake-up is applied when that tick is over."""
        context = self._context
        if context is not None and context.runner.suspended:
            context.late_wakes.append(self)
            return
        node = self
        while node._quiet:
            node._quiet = False
            link = node._parent
            if link is None:
                return
            parent = link()
            if parent is None:  # a node kept after its tree was dropped
                return
            parent._child_woke(node._child_index)
            node = parent

    def _parent_node(self) -> TreeNode | None:
        """The parent, or None for a root, or when the parent is gone: a node kept after its
        tree was dropped keeps its children (it holds them) but not its parent."""
        link = self._parent
        return link() if link is not None else None

    def _may_be_quiet(self) -> bool:
        """A RUNNING node may be quiet only without ``_while``: that one is evaluated on
        every tick, so such a node must always be ticked."""
        conditions = self._conditions
        return conditions is None or not conditions.ticked_always

    # -- tick callbacks (BT.CPP setPreTickFunction, setPostTickFunction, setTickMonitorCallback)
    def _callbacks(self) -> Conditions:
        conditions = self._conditions
        if conditions is None:
            conditions = self._conditions = Conditions()
        elif type(conditions) is SharedConditions:
            conditions = self._conditions = conditions.copy()
        return conditions

    def _drop_callbacks_if_empty(self) -> None:
        conditions = self._conditions
        if conditions is not None and not conditions.has_any():
            self._conditions = None

    def set_pre_tick_function(self, callback: PreTickCallback | None) -> None:
        """Call ``callback(node)`` before each tick of this node that no pre-condition
        decided, while it is IDLE or RUNNING; a SUCCESS or FAILURE it returns is used
        instead of calling ``tick()`` (BT.CPP ``setPreTickFunction``). None removes it."""
        self._callbacks().pre_tick = callback
        self._wake()  # a quiet node is not ticked: this one must be, and its ancestors
        self._drop_callbacks_if_empty()

    def set_post_tick_function(self, callback: PostTickCallback | None) -> None:
        """Call ``callback(node, status)`` after each tick (after the post-conditions); a
        SUCCESS or FAILURE it returns replaces the status (BT.CPP ``setPostTickFunction``).
        None removes it."""
        self._callbacks().post_tick = callback
        self._wake()
        self._drop_callbacks_if_empty()

    def set_tick_monitor_callback(self, callback: TickMonitorCallback | None) -> None:
        """Call ``callback(node, status, seconds)`` after each call of ``tick()``, with the
        time it took (BT.CPP ``setTickMonitorCallback``). None removes it."""
        self._callbacks().tick_monitor = callback
        self._drop_callbacks_if_empty()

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
    def get_input(self, port: str, default: Any = _NO_VALUE) -> Any:
        """Read an input port: its literal, or its blackboard entry, converted to its type.

        A port not given in the XML reads its declared default (a value default is cast to
        the port's type). ``default``, when passed, is returned instead of raising when there
        is no value to read: the port has neither an XML value nor a declared default, or its
        entry is missing or empty. A value that does not convert still raises.

        Raises:
            PortError: the node type does not declare ``port``.
            BlackboardError: the port refers to an entry that is missing or empty, or no
                value was given and the port has no default (without ``default``); the value
                does not convert to the port's type.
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
                if default is not _NO_VALUE:
                    return default
                raise BlackboardError(
                    f"get_input() of node '{self.full_path}' failed because neither the "
                    f"manifest nor the XML contain the key: [{port}]",
                    port,
                )
            # A text default is in config.input_ports (the builder put it there); a value
            # default is cast to the port's type, as BT.CPP does (default=1 on a float port
            # reads 1.0).
            return self._cast(port, info.type, info.default)
        if isinstance(source, _Literal):
            value = source.value
            if value is _UNCONVERTED:
                value = source.value = self._convert(port, source.text)
            return value
        entry = self.config.blackboard.get_entry(source)
        if entry is None or entry.value is EMPTY:
            if default is not _NO_VALUE:
                return default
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
        if type(value) is target and (target is not int or INT64_MIN <= value <= INT64_MAX):
            return value  # the entry holds the port's type (an int within int64)
        if isinstance(value, str) and target is not str:
            return self._convert(port, value)
        return self._cast(port, target, value)

    def _cast(self, port: str, target: Any, value: object) -> object:
        """A value that is not text as the port's type (numbers checked, see convert.py)."""
        if target is None or target is object:
            return value
        try:
            return cast_value(value, target)
        except ValueError as exc:
            raise BlackboardError(
                f"get_input() of node '{self.full_path}' port [{port}]: {exc}", port
            ) from None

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
