"""BatchLogger: observers that take a tree's status changes in batches, off the hot path.

A tick of a wide tree makes thousands of status changes; calling every logger for each one
would multiply the cost of the tick. Instead the tick records each change as three C-level
list appends (see ``_recorder``), and the changes are handed to each logger in order, in
batches whose repeated ticks are shared (``_segments``: what a logger derives from a tick is
computed once, however often the tick repeats):

* at the end of a tick, once ``BATCH_SIZE`` changes are waiting or ``FLUSH_INTERVAL``
  seconds have passed since the last hand-over;
* when any of the tree's batch loggers is flushed, closed, enabled, disabled or queried
  (``TreeObserver`` statistics are always up to date when read);
* when a logger joins or leaves, so that each one gets exactly the changes of its lifetime.

Timestamps are ``TreeContext.observer_time()`` seconds (the event loop's clock anchored to
the wall clock: virtual under ``aiobt.testing``): one per tick, taken when the tick starts,
for every change of that tick; one per change outside ticks (a halt from ``halt_tree()``).

An exception raised by ``consume()`` does not break the tick: that logger is stopped and the
error is raised by its next ``flush()`` or ``close()``.
"""

from __future__ import annotations

__all__ = ("BATCH_SIZE", "FLUSH_INTERVAL", "BatchLogger", "Transition")

from collections.abc import Sequence
from types import TracebackType
from typing import TYPE_CHECKING

from ..status import NodeStatus
from ._recorder import BATCH_SIZE, FLUSH_INTERVAL, recorder_of
from ._segments import Batch

if TYPE_CHECKING:
    from typing_extensions import Self

    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: One status change: ``(timestamp in seconds, node, previous status, new status)``.
Transition = tuple[float, "TreeNode", NodeStatus, NodeStatus]

IDLE = NodeStatus.IDLE


class BatchLogger:
    """Base class of loggers fed in batches; override ``consume`` (and ``_flush_output``).

    ``enabled = False`` pauses the logger; ``transition_to_idle = False`` drops the changes
    back to IDLE; ``close()`` (or leaving ``with logger:``) hands over what is pending,
    detaches the logger and closes its output. Like ``StatusChangeLogger``, it sees every
    change of every node, SKIPPED included (``IDLE -> SKIPPED -> IDLE``, see
    docs/differences.md).

    Args:
        tree: the tree to observe.
        batched: take the changes in batches (the default). ``False`` calls ``consume`` with
            each change as it happens (one call per change: use it only when ``consume``
            must see the tree at that very moment).
    """

    def __init__(self, tree: Tree, *, batched: bool = True) -> None:
        self.tree = tree
        self.transition_to_idle = True
        self._enabled = True
        self._closed = False
        self._error: BaseException | None = None
        self._batched = batched
        self._recorder = recorder_of(tree)
        if batched:
            self._recorder.attach(self)
        else:
            self._recorder.add_callback(self._on_change)

    # -- what subclasses implement ------------------------------------------------------------
    def consume(self, transitions: Sequence[Transition]) -> None:
        """Called with the transitions since the last call, in order. Override it."""

    def _consume_batch(self, batch: Batch) -> None:
        """Take a batch as the recorder delivers it. aiobt's loggers override this to work on
        the codes directly; by default, ``consume`` gets the batch as transitions."""
        self.consume(batch.transitions())

    def _flush_output(self) -> None:
        """Push what ``consume`` wrote to the output (a file's buffer...)."""

    def _close_output(self) -> None:
        """Release the output; called once, after the last ``consume``."""

    # -- the lifecycle --------------------------------------------------------------------------
    @property
    def enabled(self) -> bool:
        """Whether transitions are logged."""
        return self._enabled

    @enabled.setter
    def enabled(self, flag: bool) -> None:
        if flag != self._enabled:
            self._drain()  # the pending ones belong to the old setting
            self._enabled = flag

    @property
    def closed(self) -> bool:
        return self._closed

    def _receive(self, batch: Batch) -> None:
        if not self._enabled or self._error is not None:
            return
        if not self.transition_to_idle:
            batch = batch.without_idle()
        try:
            self._consume_batch(batch)
        except Exception as exc:  # the tick goes on; flush() or close() reports it
            self._error = exc

    def _on_change(
        self, timestamp: float, node: TreeNode, prev: NodeStatus, status: NodeStatus
    ) -> None:
        """An unbatched logger's callback, on each change."""
        if not self._enabled or self._error is not None:
            return
        if status is IDLE and not self.transition_to_idle:
            return
        try:
            self.consume([(timestamp, node, prev, status)])
        except Exception as exc:  # the tick goes on; flush() or close() reports it
            self._error = exc

    def _drain(self) -> None:
        """Make sure ``consume`` has seen every transition so far."""
        if not self._closed and self._batched:
            self._recorder.deliver()

    def _raise_error(self) -> None:
        error = self._error
        if error is not None:
            self._error = None
            raise error

    def flush(self) -> None:
        """Log every transition so far and push it to the output.

        Raises:
            Exception: what ``consume`` raised since the last ``flush``/``close`` (the
                logger stopped logging then).
        """
        self._drain()
        self._raise_error()
        if not self._closed:
            self._flush_output()

    def close(self) -> None:
        """Log what is pending, stop observing the tree and close the output (idempotent).

        Raises:
            Exception: what ``consume`` raised, if it failed.
        """
        if self._closed:
            return
        try:
            if self._batched:
                self._recorder.detach(self)
            else:
                self._recorder.remove_callback(self._on_change)
        finally:
            self._closed = True
            try:
                self._close_output()
            finally:
                self._raise_error()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
