"""BatchLogger: observers that take a tree's status changes in batches, off the hot path.

A tick of a wide tree makes thousands of status changes; calling every logger for each one
would multiply the cost of the tick. Instead, every ``BatchLogger`` of a tree shares one
``_TransitionBuffer``: a single observer (through ``TreeNode._notify``, like any
``StatusChangeLogger``) that appends ``(timestamp, node, prev, status)`` to a list. The
list is handed to each logger's ``consume()`` in order:

* when it holds ``BATCH_SIZE`` transitions, or ``FLUSH_INTERVAL`` seconds passed since the
  last hand-over (checked on each transition, so while the tree changes);
* when any of the tree's batch loggers is flushed, closed, enabled, disabled or queried
  (``TreeObserver`` statistics are always up to date when read);
* when a logger joins or leaves, so that each one gets exactly the transitions of its
  lifetime.

Timestamps are ``time.time()`` seconds, taken once per transition by ``TreeNode._notify``.
An exception raised by ``consume()`` does not break the tick: that logger is stopped and the
error is raised by its next ``flush()`` or ``close()``.
"""

from __future__ import annotations

__all__ = ("BATCH_SIZE", "FLUSH_INTERVAL", "BatchLogger", "Transition")

import weakref
from collections.abc import Callable, Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Final

from ..status import NodeStatus

if TYPE_CHECKING:
    from typing_extensions import Self

    from .._context import TreeContext
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: One status change: ``(time.time() seconds, node, previous status, new status)``.
Transition = tuple[float, "TreeNode", NodeStatus, NodeStatus]

#: Transitions kept before they are handed to the loggers.
BATCH_SIZE: Final = 1024
#: Seconds after which pending transitions are handed over anyway (while the tree changes).
FLUSH_INTERVAL: Final = 0.1

IDLE = NodeStatus.IDLE


class _TransitionBuffer:
    """The one recorder of a tree shared by its batch loggers (see the module docstring)."""

    def __init__(self, context: TreeContext) -> None:
        self._observers = context.observers
        self.loggers: list[BatchLogger] = []
        records: list[Transition] = []
        self._records = records
        append = records.append
        deadline = 0.0

        def record(timestamp: float, node: TreeNode, prev: NodeStatus, status: NodeStatus) -> None:
            nonlocal deadline
            append((timestamp, node, prev, status))
            if timestamp >= deadline or len(records) >= BATCH_SIZE:
                deadline = timestamp + FLUSH_INTERVAL
                self.deliver()

        self._record: Callable[[float, TreeNode, NodeStatus, NodeStatus], None] = record

    def deliver(self) -> None:
        """Hand the pending transitions to every logger, in order."""
        records = self._records
        if not records:
            return
        batch = records[:]
        records.clear()
        for logger in tuple(self.loggers):
            logger._receive(batch)

    def attach(self, logger: BatchLogger) -> None:
        self.deliver()
        if not self.loggers:
            self._observers.append(self._record)
        self.loggers.append(logger)

    def detach(self, logger: BatchLogger) -> None:
        self.deliver()
        self.loggers.remove(logger)
        if not self.loggers:
            self._observers.remove(self._record)


_BUFFERS: weakref.WeakKeyDictionary[TreeContext, _TransitionBuffer] = weakref.WeakKeyDictionary()


def _buffer_of(tree: Tree) -> _TransitionBuffer:
    context = tree._context
    buffer = _BUFFERS.get(context)
    if buffer is None:
        buffer = _BUFFERS[context] = _TransitionBuffer(context)
    return buffer


class _DirectFeed:
    """A logger's own observer, for loggers that must see each change when it happens."""

    def __init__(self, context: TreeContext, logger: BatchLogger) -> None:
        self._observers = context.observers
        receive = logger._receive

        def record(timestamp: float, node: TreeNode, prev: NodeStatus, status: NodeStatus) -> None:
            receive([(timestamp, node, prev, status)])

        self._record = record
        self._observers.append(record)

    def deliver(self) -> None:
        """Nothing is ever pending."""

    def detach(self, logger: BatchLogger) -> None:
        self._observers.remove(self._record)


class BatchLogger:
    """Base class of loggers fed in batches; override ``consume`` (and ``_flush_output``).

    ``enabled = False`` pauses the logger; ``transition_to_idle = False`` drops the changes
    back to IDLE; ``close()`` (or leaving ``with logger:``) hands over what is pending,
    detaches the logger and closes its output. Like ``StatusChangeLogger``, it sees every
    change of every node, SKIPPED included (``IDLE -> SKIPPED -> IDLE``, see
    docs/differences.md).

    Args:
        tree: the tree to observe.
        batched: share the tree's buffer (the default). ``False`` calls ``consume`` with each
            change as it happens (one call per change: use it only when ``consume`` must see
            the tree at that very moment).
    """

    def __init__(self, tree: Tree, *, batched: bool = True) -> None:
        self.tree = tree
        self.transition_to_idle = True
        self._enabled = True
        self._closed = False
        self._error: BaseException | None = None
        self._buffer: _TransitionBuffer | _DirectFeed
        if batched:
            buffer = _buffer_of(tree)
            buffer.attach(self)
            self._buffer = buffer
        else:
            self._buffer = _DirectFeed(tree._context, self)

    # -- what subclasses implement ------------------------------------------------------------
    def consume(self, transitions: Sequence[Transition]) -> None:
        """Called with the transitions since the last call, in order. Override it."""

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
            self._buffer.deliver()  # the pending ones belong to the old setting
            self._enabled = flag

    @property
    def closed(self) -> bool:
        return self._closed

    def _receive(self, batch: list[Transition]) -> None:
        if not self._enabled or self._error is not None:
            return
        if not self.transition_to_idle:
            batch = [t for t in batch if t[3] is not IDLE]
        try:
            self.consume(batch)
        except Exception as exc:  # the tick goes on; flush() or close() reports it
            self._error = exc

    def _drain(self) -> None:
        """Make sure ``consume`` has seen every transition so far."""
        if not self._closed:
            self._buffer.deliver()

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
            self._buffer.detach(self)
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
