"""A live web viewer of running trees: an ASGI app to mount in a Starlette or FastAPI service,
and what ``aiobt run --web`` serves. Needs the ``web`` extra: ``pip install 'aiobt[web]'``."""

from __future__ import annotations

__all__ = ("Viewer", "replay_viewer", "viewer")

from typing import TYPE_CHECKING

try:
    from .app import Viewer
except ImportError as error:  # pragma: no cover - exercised without the extra
    raise ImportError(
        f"aiobt.web needs the web extra ({error.name} is missing): pip install 'aiobt[web]'"
    ) from error

if TYPE_CHECKING:
    from collections.abc import Sequence
    from pathlib import Path

    from ..tree import Tree


def viewer(
    *trees: Tree,
    writable: bool = False,
    title: str = "aiobt viewer",
    logs: Sequence[str | Path] = (),
    breakpoints: bool = False,
) -> Viewer:
    """The viewer of ``trees``: an ASGI app (see :class:`Viewer`).

    Args:
        trees: the trees to show; more can be added later with ``add_tree``.
        writable: let the page write blackboard entries; read-only by default.
        title: the page's title.
        logs: ``.btlog`` files to replay with a time slider, after the trees.
        breakpoints: let the page set breakpoints (pause before a node, continue); none by
            default.

    Raises:
        LoggerError: a log cannot be read.
    """
    return Viewer(*trees, writable=writable, title=title, logs=logs, breakpoints=breakpoints)


def replay_viewer(path: str | Path, title: str = "aiobt replay") -> Viewer:
    """The viewer of the run a ``.btlog`` recorded: the tree, and a time slider over the run
    that colours every node with its status at that time.

    Raises:
        LoggerError: the file cannot be read, or is not a FileLogger2 log.
    """
    return Viewer(title=title, logs=[path])
