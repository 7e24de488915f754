"""TransitionRecorder: the ``"NAME PREV->NEW"`` lines of a tree, per call, for ``==`` asserts.

The format is the one of the shared conformance cases (BT.CPP's ``StdCoutLogger`` without
the padding): the node's name, a space, the previous and the new status joined by ``->``.
IDLE is included; SKIPPED only with ``skipped=True`` (BT.CPP notifies none)::

    recorder = TransitionRecorder(tree)
    async with tree:
        await tree.tick_once()
        await tree.tick_once()
    assert recorder.ticks == [
        ["Sequence IDLE->RUNNING", "MoveBase IDLE->RUNNING"],
        ["MoveBase RUNNING->SUCCESS", "Sequence RUNNING->SUCCESS",
         "MoveBase SUCCESS->IDLE", "Sequence SUCCESS->IDLE"],
    ]
"""

from __future__ import annotations

__all__ = ("TransitionRecorder",)

import functools
from collections.abc import Awaitable, Callable
from typing import TYPE_CHECKING, Any

from ..observers.base import StatusChangeLogger
from ..status import NodeStatus

if TYPE_CHECKING:
    from ..nodes.tree_node import TreeNode
    from ..tree import Tree

#: The Tree methods that end a step of the recorder, and whether each one is a tick.
_STEP_METHODS = {
    "tick_once": True,
    "tick_exactly_once": True,
    "tick_while_running": True,
    "halt_tree": False,
}
_HOOKS_ATTRIBUTE = "_aiobt_testing_step_hooks"

StepListener = Callable[[str], None]


def _step_listeners(tree: Tree) -> list[StepListener]:
    """The listeners told after each call of a step method of ``tree`` (installed once).

    The wrappers are instance attributes of this one tree: other trees, and the class, are
    untouched. ``run()`` calls ``tick_while_running()``, so it is one step too.
    """
    listeners: list[StepListener] | None = tree.__dict__.get(_HOOKS_ATTRIBUTE)
    if listeners is not None:
        return listeners
    hooks: list[StepListener] = []
    for name in _STEP_METHODS:
        method: Callable[..., Awaitable[Any]] = getattr(tree, name)

        def wrap(method: Callable[..., Awaitable[Any]], name: str) -> Callable[..., Awaitable[Any]]:
            @functools.wraps(method)
            async def step(*args: Any, **kwargs: Any) -> Any:
                try:
                    return await method(*args, **kwargs)
                finally:
                    for listener in tuple(hooks):
                        listener(name)

            return step

        setattr(tree, name, wrap(method, name))
    tree.__dict__[_HOOKS_ATTRIBUTE] = hooks
    return hooks


class TransitionRecorder(StatusChangeLogger):
    """Records every status change of ``tree`` as ``"NAME PREV->NEW"``, grouped per call.

    * ``steps``: one list per call of ``tick_once``, ``tick_exactly_once``,
      ``tick_while_running`` (and so ``run``) or ``halt_tree``, in order; ``ticks`` keeps
      the tick calls only.
    * ``current``: the lines since the last call ended (changes made outside any call, such
      as the halts when ``async with tree`` closes, wait here for the next call).
    * ``take()``: the lines since the previous ``take()``, whatever the calls were: group
      by hand.
    * ``lines``: everything, in order.

    Args:
        tree: the tree to observe.
        use_path: label nodes by their unique ``full_path`` instead of their name.
        transition_to_idle: record the changes back to IDLE (the conformance format does).
        skipped: record a skipped node's ``IDLE->SKIPPED`` and ``SKIPPED->IDLE`` (BT.CPP
            notifies nothing, so the conformance format has neither).
    """

    def __init__(
        self,
        tree: Tree,
        *,
        use_path: bool = False,
        transition_to_idle: bool = True,
        skipped: bool = False,
    ) -> None:
        super().__init__(tree)
        self.transition_to_idle = transition_to_idle
        self.show_skipped = skipped
        self.use_path = use_path
        self.lines: list[str] = []
        self.steps: list[list[str]] = []
        #: The method name of each step, parallel to ``steps``.
        self.step_calls: list[str] = []
        self.current: list[str] = []
        self._taken = 0
        self._listeners = _step_listeners(tree)
        self._listeners.append(self._end_step)

    def callback(
        self, timestamp: float, node: TreeNode, prev_status: NodeStatus, status: NodeStatus
    ) -> None:
        label = node.full_path if self.use_path else node.name
        line = f"{label} {prev_status.name}->{status.name}"
        self.lines.append(line)
        self.current.append(line)

    def _end_step(self, method: str) -> None:
        self.steps.append(self.current)
        self.step_calls.append(method)
        self.current = []

    @property
    def ticks(self) -> list[list[str]]:
        """The lines of each tick call (``steps`` without the ``halt_tree`` calls)."""
        return [
            lines
            for lines, method in zip(self.steps, self.step_calls, strict=True)
            if _STEP_METHODS[method]
        ]

    def take(self) -> list[str]:
        """The lines recorded since the previous ``take()`` (or since the start)."""
        taken = self.lines[self._taken :]
        self._taken = len(self.lines)
        return taken

    def clear(self) -> None:
        """Forget everything recorded so far."""
        self.lines.clear()
        self.steps.clear()
        self.step_calls.clear()
        self.current = []
        self._taken = 0

    def close(self) -> None:
        """Stop recording (what was recorded stays readable)."""
        if self._end_step in self._listeners:
            self._listeners.remove(self._end_step)
        super().close()

    def __enter__(self) -> TransitionRecorder:
        return self

    def __repr__(self) -> str:
        return f"<TransitionRecorder {len(self.lines)} lines in {len(self.steps)} steps>"
