"""OpenTelemetryObserver: a span per tree run and per node run, parented as the tree is, so a
service that exports traces sees its trees in the same backend. Needs the ``otel`` extra
(``pip install 'aiobt[otel]'``: the OpenTelemetry API; the service brings the SDK).

A node's *run* goes from the status change that leaves IDLE to the one that completes it
(SUCCESS, FAILURE, SKIPPED) or halts it (RUNNING -> IDLE). A node that completes within one
tick gets a span of that instant. A parent's span starts when its first child's does: parents
change status after their children in the same tick, and the span must already be there.
"""

from __future__ import annotations

__all__ = ("OpenTelemetryObserver",)

import time
from collections.abc import Collection
from typing import TYPE_CHECKING, Final

try:
    from opentelemetry import context as otel_context
    from opentelemetry import trace
except ImportError as error:  # pragma: no cover - exercised without the extra
    raise ImportError(
        "aiobt.observers.otel needs the otel extra (opentelemetry-api is missing): "
        "pip install 'aiobt[otel]'"
    ) from error

from ..status import NodeStatus, NodeType
from .base import StatusChangeLogger

if TYPE_CHECKING:
    from opentelemetry.context import Context
    from opentelemetry.trace import Span, Tracer, TracerProvider

    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

_COMPLETED: Final = frozenset({NodeStatus.SUCCESS, NodeStatus.FAILURE, NodeStatus.SKIPPED})
ALL_KINDS: Final = frozenset(NodeType)


def _ns(timestamp: float) -> int:
    return int(timestamp * 1_000_000_000)


class OpenTelemetryObserver(StatusChangeLogger):
    """Spans for ``tree``: ``tree <ID>`` per run of the tree, and one per node run under it.

    Attributes of a node span: ``aiobt.node.path``, ``aiobt.node.id`` (registration ID),
    ``aiobt.node.name``, ``aiobt.node.uid``, ``aiobt.node.kind``, and when it ends
    ``aiobt.node.status`` (the status it ended in; ``IDLE`` when halted) and
    ``aiobt.node.halted``. The tree span has ``aiobt.tree.id``, ``aiobt.tree.status`` and
    ``aiobt.tree.halted``.

    Args:
        tree: the tree to trace.
        tracer: the tracer to use (default: ``aiobt``'s from ``tracer_provider``, or from the
            global provider).
        tracer_provider: where the default tracer comes from.
        parent: the context the tree spans are children of (default: the current context
            when the observer is created, e.g. inside a request's span).
        kinds: the node types that get spans (default: all); a span's parent is then the
            nearest ancestor of those types, or the tree span.
        failure_is_error: mark spans that end in FAILURE with the ERROR status (off by
            default: a FAILURE is ordinary control flow in a Fallback).
    """

    def __init__(
        self,
        tree: Tree,
        tracer: Tracer | None = None,
        *,
        tracer_provider: TracerProvider | None = None,
        parent: Context | None = None,
        kinds: Collection[NodeType] = ALL_KINDS,
        failure_is_error: bool = False,
    ) -> None:
        from .. import __version__

        super().__init__(tree)
        self._tracer = tracer or trace.get_tracer(
            "aiobt", __version__, tracer_provider=tracer_provider
        )
        self._parent_context = parent if parent is not None else otel_context.get_current()
        self._kinds = frozenset(kinds)
        self._failure_is_error = failure_is_error
        self._tree_id = tree.subtrees[0].tree_id
        self._root = tree.root_node
        self._parent: dict[int, TreeNode | None] = {id(self._root): None}
        for node in tree.iter_nodes():
            for child in node.iter_children():
                self._parent[id(child)] = node
        self._spans: dict[int, Span] = {}
        self._tree_span: Span | None = None

    # -- spans --------------------------------------------------------------------------------
    def _context_of(self, node: TreeNode | None) -> Context:
        """The context a span for a child of ``node`` is started in."""
        while node is not None and id(node) not in self._spans:
            node = self._parent[id(node)]
        span = self._spans[id(node)] if node is not None else self._tree_span
        assert span is not None
        return trace.set_span_in_context(span, self._parent_context)

    def _open_tree(self, timestamp: float) -> None:
        if self._tree_span is None:
            self._tree_span = self._tracer.start_span(
                f"tree {self._tree_id}",
                context=self._parent_context,
                start_time=_ns(timestamp),
                attributes={"aiobt.tree.id": self._tree_id},
            )

    def _open(self, node: TreeNode, timestamp: float) -> None:
        self._open_tree(timestamp)
        missing: list[TreeNode] = []
        current: TreeNode | None = node
        while current is not None and id(current) not in self._spans:
            if current.node_type in self._kinds:
                missing.append(current)
            current = self._parent[id(current)]
        for each in reversed(missing):  # ancestors first
            self._spans[id(each)] = self._tracer.start_span(
                each.registration_id or each.name,
                context=self._context_of(self._parent[id(each)]),
                start_time=_ns(timestamp),
                attributes={
                    "aiobt.node.path": each.full_path,
                    "aiobt.node.id": each.registration_id,
                    "aiobt.node.name": each.name,
                    "aiobt.node.uid": each.uid,
                    "aiobt.node.kind": each.node_type.value,
                },
            )

    def _close(self, node: TreeNode, timestamp: float, status: NodeStatus, halted: bool) -> None:
        span = self._spans.pop(id(node), None)
        if span is not None:
            span.set_attribute("aiobt.node.status", status.name)
            span.set_attribute("aiobt.node.halted", halted)
            if self._failure_is_error and status is NodeStatus.FAILURE:
                span.set_status(trace.Status(trace.StatusCode.ERROR, "FAILURE"))
            span.end(end_time=_ns(timestamp))
        if node is self._root:
            self._close_tree(timestamp, status, halted)

    def _close_tree(self, timestamp: float, status: NodeStatus, halted: bool) -> None:
        for span in self._spans.values():  # left open by a halt that skipped them
            span.set_attribute("aiobt.node.halted", True)
            span.end(end_time=_ns(timestamp))
        self._spans.clear()
        if self._tree_span is not None:
            self._tree_span.set_attribute("aiobt.tree.status", status.name)
            self._tree_span.set_attribute("aiobt.tree.halted", halted)
            self._tree_span.end(end_time=_ns(timestamp))
            self._tree_span = None

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        if status is NodeStatus.IDLE:
            if prev_status is NodeStatus.RUNNING:
                self._close(node, timestamp, status, True)
            return
        if id(node) not in self._spans:
            self._open(node, timestamp)
        if status in _COMPLETED:
            self._close(node, timestamp, status, False)

    def close(self) -> None:
        """Stop tracing; spans still open end now, marked halted."""

        if self._tree_span is not None:
            self._close_tree(time.time(), NodeStatus.IDLE, True)
        super().close()
