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

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        #: The child to tick next. Invariant: 0 whenever the node is not RUNNING.
        self._index = 0
        #: Children skipped in the current run.
        self._skipped = 0

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.asynch or cls.tick is not SequentialNode.tick:
            # The fused envelope below runs this class's own loop, not another tick(): a
            # subclass with its own tick() (or the yielding loop) takes the generic one.
            cls.execute_tick = TreeNode.execute_tick  # type: ignore[assignment,method-assign]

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
        """``TreeNode.execute_tick`` and ``tick()`` fused into one frame: a deep chain of
        Sequences costs one Python call per level. The envelope's steps (store the status and
        record the change, wrap an error as this node's, SKIPPED and quiet handling) are
        inlined; with pre/post-conditions or tick callbacks the generic envelope runs, with
        ``tick()`` calling this with ``envelope=False`` (the loop alone)."""
        if envelope and self._conditions is not None:
            return self._execute_tick_with_conditions()
        try:
            prev = self.status
            if prev is not RUNNING:
                if prev is IDLE:
                    self._skipped = 0
                # set_status(RUNNING), inlined.
                self.status = RUNNING
                trace = self._trace
                if trace is not None:
                    sink = trace.sink
                    sink.append(self)
                    sink.append(prev)
                    sink.append(RUNNING)
            proceed = self._continue
            children = self.children
            count = len(children)
            index = self._index
            while index < count:
                result = children[index].execute_tick()
                if result is proceed:
                    index += 1
                elif result is RUNNING:
                    self._index = index
                    if envelope:
                        self._quiet = children[index]._quiet
                    return RUNNING
                elif result is self._stop:
                    self._index = 0
                    self.reset_children()
                    if envelope:
                        self.set_status(result)
                    return result
                elif result is SKIPPED:
                    index += 1
                    self._skipped += 1
                else:
                    self._index = index
                    raise LogicError(f"[{self.name}]: A children should not return IDLE")
            result = SKIPPED if self._skipped == count else proceed
            self._index = 0
            self._skipped = 0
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
        except NodeExecutionError:
            raise
        except Exception as exc:
            raise self._wrap(exc) from exc
        if envelope:
            if result is SKIPPED:
                self._notify_skipped()
            else:
                # set_status(result), inlined.
                self.status = result
                trace = self._trace
                if trace is not None:
                    sink = trace.sink
                    sink.append(self)
                    sink.append(RUNNING)
                    sink.append(result)
        return result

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
