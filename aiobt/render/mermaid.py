"""The tree as a Mermaid flowchart (GitHub, GitLab and most Markdown viewers draw it)."""

from __future__ import annotations

__all__ = ("to_mermaid",)

from typing import Final

from ._style import KIND_COLOURS, KIND_NAMES
from .graph import DrawNode, walk

#: Mermaid's entity codes for what would end a label or start markup.
_ESCAPES: Final = {"#": "#35;", '"': "#quot;", "&": "#amp;", "<": "#lt;", ">": "#gt;"}


def _escape(text: str) -> str:
    return "".join(_ESCAPES.get(char, char) for char in text)


def _label(node: DrawNode) -> str:
    lines = [f"<b>{_escape(node.title)}</b>", *(_escape(line) for line in node.detail_lines())]
    return "<br/>".join(lines)


def _shape(node: DrawNode) -> str:
    label = _label(node)
    if node.subtree_id is not None:
        return f'{node.key}[["{label}"]]'  # the subroutine shape
    return f'{node.key}["{label}"]'


def to_mermaid(root: DrawNode, title: str | None = None) -> str:
    """Mermaid ``flowchart TD`` text; an expanded SubTree's tree is a ``subgraph``."""
    lines = ["flowchart TD"]
    if title is not None:
        lines.insert(0, f"---\ntitle: {title}\n---")
    for kind, colour in KIND_COLOURS.items():
        lines.append(f"  classDef {KIND_NAMES[kind]} fill:{colour},stroke:#555,color:#111")
    edges: list[str] = []
    for node, level in walk(root):
        pad = "  " * level
        if node is None:
            lines.append(f"{pad}end")
            continue
        lines.append(f"{pad}{_shape(node)}:::{KIND_NAMES[node.kind]}")
        edges.extend(f"  {node.key} --> {child.key}" for child in node.children)
        if node.expanded:
            lines.append(f'{pad}subgraph {node.key}_tree ["{_escape(node.subtree_id or "")}"]')
    return "\n".join([*lines, *edges]) + "\n"
