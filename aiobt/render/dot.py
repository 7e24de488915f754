"""The tree as Graphviz DOT, and an SVG made from it by Graphviz's ``dot`` when installed."""

from __future__ import annotations

__all__ = ("GraphvizError", "graphviz_available", "to_dot", "dot_to_svg")

import shutil
import subprocess
from typing import Final

from ._style import KIND_COLOURS
from .graph import DrawNode, walk

_FONT: Final = "Helvetica"
#: Seconds Graphviz gets for one picture.
_DOT_TIMEOUT: Final = 120.0


class GraphvizError(RuntimeError):
    """Graphviz's ``dot`` is missing, failed or took too long."""


def _html(text: str) -> str:
    return (
        text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")
    )


def _quoted(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _label(node: DrawNode) -> str:
    rows = [f"<B>{_html(node.title)}</B>"]
    rows.extend(f'<FONT POINT-SIZE="9">{_html(line)}</FONT>' for line in node.detail_lines())
    return "<" + "<BR/>".join(rows) + ">"


def to_dot(root: DrawNode, title: str | None = None) -> str:
    """DOT text: one box per node, an expanded SubTree's tree in a dashed cluster."""
    lines = [
        f"digraph {_quoted(title or 'tree')} {{",
        f'  graph [rankdir=TB, fontname="{_FONT}", nodesep=0.25, ranksep=0.45];',
        f'  node [shape=box, style="rounded,filled", fontname="{_FONT}", fontsize=11, '
        'color="#555555", margin="0.12,0.06"];',
        '  edge [color="#666666", arrowsize=0.6];',
    ]
    edges: list[str] = []
    for node, level in walk(root):
        pad = "  " * level
        if node is None:
            lines.append(f"{pad}}}")
            continue
        shape = ", peripheries=2" if node.subtree_id is not None else ""
        lines.append(
            f'{pad}{node.key} [label={_label(node)}, fillcolor="{KIND_COLOURS[node.kind]}"{shape}];'
        )
        edges.extend(f"  {node.key} -> {child.key};" for child in node.children)
        if node.expanded:
            lines.append(f"{pad}subgraph cluster_{node.key} {{")
            lines.append(
                f'{pad}  label={_quoted(node.subtree_id or "")}; style="dashed,rounded"; '
                'color="#999999"; fontsize=10;'
            )
    return "\n".join([*lines, *edges, "}"]) + "\n"


def graphviz_available() -> bool:
    """Whether Graphviz's ``dot`` is on the PATH."""
    return shutil.which("dot") is not None


def dot_to_svg(dot: str) -> str:
    """Lay out DOT text with Graphviz's ``dot`` and return the SVG.

    Raises:
        GraphvizError: ``dot`` is not installed, fails, or takes longer than two minutes.
    """
    program = shutil.which("dot")
    if program is None:
        raise GraphvizError("Graphviz's `dot` is not installed")
    try:
        done = subprocess.run(
            [program, "-Tsvg"],
            input=dot.encode(),
            capture_output=True,
            timeout=_DOT_TIMEOUT,
            check=False,
        )
    except subprocess.TimeoutExpired as error:
        raise GraphvizError(f"`dot -Tsvg` took longer than {_DOT_TIMEOUT:g} s") from error
    if done.returncode != 0:
        message = done.stderr.decode(errors="replace").strip()
        raise GraphvizError(f"`dot -Tsvg` failed (exit status {done.returncode}): {message}")
    return done.stdout.decode()
