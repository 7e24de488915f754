"""A live web viewer of running trees: an ASGI app to mount in a Starlette or FastAPI service,
and what ``aiobt run --web`` serves. Needs the ``web`` extra: ``pip install 'aiobt[web]'``."""

from __future__ import annotations

__all__ = ("Viewer", "viewer")

from typing import TYPE_CHECKING

try:
    from .app import Viewer
except ImportError as error:  # pragma: no cover - exercised without the extra
    raise ImportError(
        f"aiobt.web needs the web extra ({error.name} is missing): pip install 'aiobt[web]'"
    ) from error

if TYPE_CHECKING:
    from ..tree import Tree


def viewer(*trees: Tree, writable: bool = False, title: str = "aiobt viewer") -> Viewer:
    """The viewer of ``trees``: an ASGI app (see :class:`Viewer`).

    Args:
        trees: the trees to show; more can be added later with ``add_tree``.
        writable: let the page write blackboard entries; read-only by default.
        title: the page's title.
    """
    return Viewer(*trees, writable=writable, title=title)
