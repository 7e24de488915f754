"""Pictures of trees: Mermaid, Graphviz DOT, and SVG (Graphviz's when installed, else a
pure-Python layout), with node kinds, ports and pre/post conditions (``aiobt render``)."""

from __future__ import annotations

__all__ = (
    "FORMATS",
    "DrawNode",
    "GraphvizError",
    "build_graph",
    "default_tree_id",
    "graphviz_available",
    "render",
    "to_dot",
    "to_mermaid",
    "to_svg",
)

from typing import Final, Literal

from .dot import GraphvizError, dot_to_svg, graphviz_available, to_dot
from .graph import DrawNode, build_graph, default_tree_id
from .mermaid import to_mermaid
from .svg import to_svg

FORMATS: Final = ("mermaid", "dot", "svg")
Engine = Literal["auto", "builtin", "graphviz"]


def render(
    root: DrawNode, output_format: str, *, title: str | None = None, engine: Engine = "auto"
) -> str:
    """The picture of ``root`` in ``output_format`` (``mermaid``, ``dot`` or ``svg``).

    For SVG, ``engine`` picks the layout: ``graphviz`` (its ``dot``), ``builtin`` (pure
    Python), or ``auto``: Graphviz when installed, else the built-in one.

    Raises:
        ValueError: an unknown format.
        GraphvizError: ``engine="graphviz"`` and Graphviz is missing or fails.
    """
    if output_format == "mermaid":
        return to_mermaid(root, title)
    if output_format == "dot":
        return to_dot(root, title)
    if output_format != "svg":
        raise ValueError(f"unknown format {output_format!r} (formats: {', '.join(FORMATS)})")
    if engine == "graphviz" or (engine == "auto" and graphviz_available()):
        return dot_to_svg(to_dot(root, title))
    return to_svg(root, title)
