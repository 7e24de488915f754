"""The algorithm shared by ``Sequence``/``AsyncSequence`` and ``Fallback``/``AsyncFallback``
(BT.CPP src/controls/sequence_node.cpp, fallback_node.cpp): the same loop with SUCCESS and
FAILURE swapped."""

from __future__ import annotations

__all__ = ("SequentialNode",)

from typing import ClassVar

from ...errors import LogicError, NodeExecutionError
from ...status import NodeStatus
from ..control_node import ControlNode
from ..tree_node import NodeConfig, TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


class SequentialNode(ControlNode):
    """Ticks its children in order while they return ``_continue``; a child returning
    ``_stop`` ends the run with ``_stop``; after the last child the run ends with
    ``_continue`` (SKIPPED when every child of the run was skipped). See ``SequenceNode`` and
    ``FallbackNode`` for the full contract."""

    #: The child status that moves on to the next child, and the node's result after the last.
    _continue: ClassVar[NodeStatus]
    #: The child status that halts and resets every child and becomes the node's result.
    _stop: ClassVar[NodeStatus]

    #: True for the async variants: yield (RUNNING plus a wake-up) after a child that went
    #: from IDLE to ``_continue`` within this tick.
    asynch: ClassVar[bool] = False

    _forwards_quiet: ClassVar[bool] = True
    _walked = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The child to tick next. Invariant: 0 whenever the node is not RUNNING.
        self._index = 0
        #: Children skipped in the current run.
        self._skipped = 0
        #: ``_continue`` and ``_walked``, read on every tick: instance attributes are read
        #: faster than class ones (CPython 3.11 specializes only the former).
        self._proceed = self._continue
        self._walked = self._walked

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.asynch or cls.tick is not SequentialNode.tick:
            # The fused envelope below runs this class's own loop, not another tick(): a
            # subclass with its own tick() (or the yielding loop) takes the generic one.
            cls.execute_tick = TreeNode.execute_tick  # type: ignore[assignment,method-assign]
        # Walked by a parent's execute_tick only when that is this class's path.
        cls._walked = cls.execute_tick is SequentialNode.execute_tick

    def tick(self) -> NodeStatus:
        if self.asynch:
            self._start_run()
            return self._tick_yielding()
        return SequentialNode.execute_tick(self, envelope=False)

    def _start_run(self) -> None:
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._skipped = 0
            self.set_status(RUNNING)

    def execute_tick(self, envelope: bool = True) -> NodeStatus:
        """``TreeNode.execute_tick`` and ``tick()`` fused, walking down chains of Sequences
        and Fallbacks in this one frame.

        The envelope's steps (store the status and record the change, wrap an error as this
        node's, SKIPPED and quiet handling) are inlined; with pre/post-conditions or tick
        callbacks the generic envelope runs, with ``tick()`` calling this with
        ``envelope=False`` (the loop alone).

        Entering a node's run, the child it goes on with (the first, or the RUNNING one) is
        entered too, without a call, when it would take this same path: a ``_walked`` class,
        no conditions or tick callbacks, ``node`` its parent (the way back up), and its
        ``execute_tick`` this one, not one set on the instance (the explorer and the
        recorder wrap it there: that must be called). So on down the chain. When a walked
        node's run stops or ends, its result is applied to its parent (``_parent``, the
        child at its ``_index``), whose loop goes on here; the parent's other children are
        called. Past ~60 nested calls CPython maps and unmaps a frame-stack chunk on every
        tick; a walked chain costs no frame per level. ``node`` is always the node whose step
        runs, so an error is wrapped as that node's, as the nested calls did.
        """
        if envelope and self._conditions is not None:
            return self._execute_tick_with_conditions()
        node: SequentialNode = self
        try:
            while True:
                # Enter ``node``'s run (or go on with it).
                prev = node.status
                if prev is not RUNNING:
                    if prev is IDLE:
                        node._skipped = 0
                    # set_status(RUNNING), inlined.
                    node.status = RUNNING
                    trace = node._trace
                    if trace is not None:
                        sink = trace.sink
                        sink.append(node)
                        sink.append(prev)
                        sink.append(RUNNING)
                proceed = node._proceed
                children = node.children
                count = len(children)
                index = node._index
                if index < count:
                    child = children[index]
                    if (
                        child._walked
                        and child._conditions is None
                        and child._parent is node
                        and getattr(child.execute_tick, "__func__", None) is _FUSED
                    ):
                        node = child  # type: ignore[assignment]
                        continue
                    result = child.execute_tick()
                else:
                    # No child (an empty node): as if one before the first had just
                    # succeeded, which ends the run below.
                    result = proceed
                    index = -1
                break
            while True:
                # ``result`` is what ``children[index]`` returned: apply it to ``node`` and
                # tick the next child, until ``node``'s run stops or ends.
                while True:
                    if result is proceed:
                        index += 1
                    elif result is RUNNING:
                        node._index = index
                        if envelope or node is not self:
                            node._quiet = children[index]._quiet
                        break
                    elif result is node._stop:
                        node._index = 0
                        node.reset_children()
                        if envelope or node is not self:
                            node.set_status(result)
                        break
                    elif result is SKIPPED:
                        index += 1
                        node._skipped += 1
                    else:
                        node._index = index
                        raise LogicError(f"[{node.name}]: A children should not return IDLE")
                    if index < count:
                        result = children[index].execute_tick()
                        continue
                    # The run is over: SKIPPED when every child of the run was skipped.
                    result = SKIPPED if node._skipped == count else proceed
                    node._index = 0
                    node._skipped = 0
                    # reset_children(), inlined: the hot path of a run that completes.
                    for child in children:
                        child_status = child.status
                        if child_status is not IDLE:
                            if child_status is RUNNING:
                                child.halt_node()  # which may leave it at any status
                                child.reset_status()
                                continue
                            # child.reset_status(), inlined.
                            child.status = IDLE
                            trace = child._trace
                            if trace is not None:
                                sink = trace.sink
                                sink.append(child)
                                sink.append(child_status)
                                sink.append(IDLE)
                    if envelope or node is not self:
                        if result is SKIPPED:
                            node._notify_skipped()
                        else:
                            # set_status(result), inlined.
                            node.status = result
                            trace = node._trace
                            if trace is not None:
                                sink = trace.sink
                                sink.append(node)
                                sink.append(RUNNING)
                                sink.append(result)
                    break
                if node is self:
                    return result
                # Back to the parent of the walked node, with its result: the parent walked
                # into the child at its ``_index`` (unchanged since, as the nested calls
                # kept their place in a local variable).
                node = node._parent  # type: ignore[assignment]
                index = node._index
                proceed = node._proceed
                children = node.children
                count = len(children)
        except NodeExecutionError:
            raise
        except Exception as exc:
            raise node._wrap(exc) from exc

    def _tick_yielding(self) -> NodeStatus:
        """The loop of the async variants: the same, plus the yield after a child that went
        from IDLE to ``_continue`` in this tick."""
        proceed = self._continue
        stop = self._stop
        children = self.children
        count = len(children)
        index = self._index
        can_wake = self._context is not None
        while index < count:
            child = children[index]
            prev = child.status
            result = child.execute_tick()
            if result is proceed:
                index += 1
                if prev is IDLE and index < count and can_wake:
                    self._index = index
                    self.emit_wake_up()
                    return RUNNING
            elif result is RUNNING:
                self._index = index
                return RUNNING
            elif result is stop:
                self._index = 0
                self.reset_children()
                return stop
            elif result is SKIPPED:
                index += 1
                self._skipped += 1
            else:
                self._index = index
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        all_skipped = self._skipped == count
        self._index = 0
        self._skipped = 0
        self.reset_children()
        return SKIPPED if all_skipped else proceed

    def _quiet_source(self) -> TreeNode | None:
        return self.children[self._index] if self._index < len(self.children) else None

    def halt(self) -> None:
        self._index = 0
        self._skipped = 0
        ControlNode.halt(self)


_FUSED = SequentialNode.execute_tick
