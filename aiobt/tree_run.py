"""``TreeRun``: the handle of a tree running in a task group (``await tree.start(group)``)."""

from __future__ import annotations

__all__ = ("TreeRun",)

from typing import TYPE_CHECKING

import anyio
import anyio.abc

from .status import NodeStatus

if TYPE_CHECKING:
    from .tree import Tree


class TreeRun:
    """A tree running as a task of a task group, as ``tree.run()`` would.

    ``await run.wait()`` gives its final status (``IDLE`` when it was cancelled or halted)
    or raises the exception that ended it; ``run.cancel()`` stops it (its nodes are halted,
    cleanups and ``_onHalted`` done); ``run.done``, ``run.status``, ``run.exception`` and
    ``run.cancelled`` tell how it ended. The exception never reaches the task group: it is
    the handle's to report, so one failing tree does not cancel its siblings.
    """

    def __init__(self, tree: Tree) -> None:
        self.tree = tree
        #: The final status, once done (``IDLE`` if it was cancelled or halted).
        self.status: NodeStatus | None = None
        #: The exception that ended the run, if one did.
        self.exception: BaseException | None = None
        #: True if the run was cancelled (``cancel()``, or its task group's cancellation).
        self.cancelled = False
        self._scope = anyio.CancelScope()
        self._done = anyio.Event()

    @property
    def done(self) -> bool:
        return self._done.is_set()

    def cancel(self) -> None:
        """Stop the run: its nodes are halted before it ends. Idempotent."""
        self._scope.cancel()

    async def wait(self) -> NodeStatus:
        """Wait for the end of the run; its final status.

        Raises:
            Exception: the exception that ended the run (a ``NodeExecutionError``...).
        """
        await self._done.wait()
        if self.exception is not None:
            raise self.exception
        assert self.status is not None
        return self.status

    async def _run(
        self, sleep: float | None, *, task_status: anyio.abc.TaskStatus[TreeRun]
    ) -> None:
        try:
            with self._scope:
                task_status.started(self)
                self.status = await self.tree.run(sleep)
        except Exception as exc:
            self.exception = exc
        finally:
            if self._scope.cancelled_caught or (self.status is None and self.exception is None):
                self.cancelled = True
                self.status = NodeStatus.IDLE
            self._done.set()

    def __repr__(self) -> str:
        state = "running" if not self.done else f"done {self.status.name if self.status else ''}"
        return f"<TreeRun {self.tree!r} {state}>"
