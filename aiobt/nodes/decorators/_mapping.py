"""The algorithm shared by ``Inverter``, ``ForceSuccess`` and ``ForceFailure``: tick the
child, map a completed child's SUCCESS and FAILURE to the node's result."""

from __future__ import annotations

__all__ = ("MappingDecorator",)

from typing import ClassVar

from ...errors import LogicError, NodeExecutionError
from ...status import NodeStatus
from ..decorator_node import DecoratorNode
from ..tree_node import TreeNode

IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


class MappingDecorator(DecoratorNode):
    """Ticks its child: RUNNING and SKIPPED are returned as they are; a child's SUCCESS or
    FAILURE resets the child and becomes ``_on_success`` or ``_on_failure``."""

    #: The node's result when the child succeeds, and when it fails.
    _on_success: ClassVar[NodeStatus]
    _on_failure: ClassVar[NodeStatus]
    #: True: a child returning IDLE is this node's error ("A children should not return
    #: IDLE", Inverter); False: IDLE is returned, and refused as the node's status.
    _refuses_idle_child: ClassVar[bool] = False

    #: While RUNNING it only ticks its RUNNING child: quiet when that child is.
    _forwards_quiet: ClassVar[bool] = True

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.tick is not MappingDecorator.tick:
            # The fused envelope below runs this class's loop, not another tick().
            cls.execute_tick = DecoratorNode.execute_tick  # type: ignore[method-assign]

    def tick(self) -> NodeStatus:
        if self.status is not RUNNING:
            self.set_status(RUNNING)
        child = self.child
        result = child.execute_tick()
        if result is SUCCESS:
            child.reset_status()  # completed: nothing to halt
            return self._on_success
        if result is FAILURE:
            child.reset_status()  # completed: nothing to halt
            return self._on_failure
        if result is IDLE and self._refuses_idle_child:
            raise LogicError(f"[{self.name}]: A children should not return IDLE")
        return result

    def execute_tick(self) -> NodeStatus:
        """``DecoratorNode.execute_tick`` (the envelope, then a completed child reset) and
        ``tick()`` fused into one frame, as ``SequentialNode.execute_tick`` does; with
        pre/post-conditions or tick callbacks, the generic envelope calls ``tick()``."""
        if self._conditions is not None:
            return DecoratorNode.execute_tick(self)
        try:
            prev = self.status
            if prev is not RUNNING:
                # set_status(RUNNING), inlined.
                self.status = RUNNING
                trace = self._trace
                if trace is not None:
                    sink = trace.sink
                    sink.append(self)
                    sink.append(prev)
                    sink.append(RUNNING)
            child = self._child
            if child is None:
                child = self.child  # raises the LogicError
            result = child.execute_tick()
            if result is SUCCESS or result is FAILURE:
                # child.reset_status(), inlined.
                child_status = child.status
                if child_status is not IDLE:
                    child.status = IDLE
                    trace = child._trace
                    if trace is not None:
                        sink = trace.sink
                        sink.append(child)
                        sink.append(child_status)
                        sink.append(IDLE)
                result = self._on_success if result is SUCCESS else self._on_failure
            elif result is IDLE and self._refuses_idle_child:
                raise LogicError(f"[{self.name}]: A children should not return IDLE")
        except NodeExecutionError:
            raise
        except Exception as exc:
            raise self._wrap(exc) from exc
        if result is RUNNING:
            # Already RUNNING: the status does not change.
            self._quiet = child.status is RUNNING and child._quiet
        elif result is SKIPPED:
            self._notify_skipped()
        elif result is IDLE:
            self.set_status(result)  # raises the LogicError
        else:
            # set_status(result), inlined.
            self.status = result
            trace = self._trace
            if trace is not None:
                sink = trace.sink
                sink.append(self)
                sink.append(RUNNING)
                sink.append(result)
        # DecoratorNode.execute_tick's last step: a child left completed is reset.
        child_status = child.status
        if child_status is SUCCESS or child_status is FAILURE:
            child.reset_status()
        return result

    def _quiet_source(self) -> TreeNode | None:
        # Forwards the quiet state of a RUNNING child only (a reset child may keep a stale
        # flag from before its halt).
        child = self._child
        return child if child is not None and child.status is RUNNING else None
