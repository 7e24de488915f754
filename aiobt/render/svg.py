"""The tree as a standalone SVG, laid out by :mod:`aiobt.render.layout` (no Graphviz)."""

from __future__ import annotations

__all__ = ("to_svg",)

from typing import Final
from xml.sax.saxutils import escape, quoteattr

from ._style import KIND_COLOURS, KIND_NAMES
from .graph import DrawNode
from .layout import LINE_HEIGHT, PAD_X, PAD_Y, TITLE_HEIGHT, clip, layout

_MARGIN: Final = 12.0
_FONT: Final = "DejaVu Sans Mono, Menlo, Consolas, monospace"


def _f(value: float) -> str:
    return f"{value:.1f}".rstrip("0").rstrip(".")


def to_svg(root: DrawNode, title: str | None = None) -> str:
    """An SVG document of the tree: boxes coloured by kind, edges, SubTree frames."""
    placed = layout(root)
    width = placed.width + 2 * _MARGIN
    height = placed.height + 2 * _MARGIN
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(width)}" height="{_f(height)}" '
        f'viewBox="0 0 {_f(width)} {_f(height)}" font-family={quoteattr(_FONT)} font-size="12">',
    ]
    if title is not None:
        out.append(f"<title>{escape(title)}</title>")
    out.append('<rect width="100%" height="100%" fill="#ffffff"/>')
    out.append(f'<g transform="translate({_f(_MARGIN)},{_f(_MARGIN)})">')
    out.extend(
        f'<g class="frame"><rect x="{_f(frame.x)}" y="{_f(frame.y)}" '
        f'width="{_f(frame.width)}" height="{_f(frame.height)}" rx="8" fill="none" '
        'stroke="#999999" stroke-dasharray="5,4"/>'
        f'<text x="{_f(frame.x + 8)}" y="{_f(frame.y + 13)}" fill="#777777" '
        f'font-size="11">{escape(clip(frame.label))}</text></g>'
        for frame in placed.frames
    )
    where = {id(box.node): box for box in placed.boxes}
    for box in placed.boxes:
        for child in box.node.children:
            target = where[id(child)]
            x1, y1 = box.x + box.width / 2, box.y + box.height
            x2, y2 = target.x + target.width / 2, target.y
            mid = (y1 + y2) / 2
            out.append(
                f'<path d="M{_f(x1)},{_f(y1)} C{_f(x1)},{_f(mid)} {_f(x2)},{_f(mid)} '
                f'{_f(x2)},{_f(y2)}" fill="none" stroke="#777777" stroke-width="1.2"/>'
            )
    out.extend(_box(box.node, box.x, box.y, box.width, box.height) for box in placed.boxes)
    out.append("</g></svg>")
    return "\n".join(out) + "\n"


def _box(node: DrawNode, x: float, y: float, width: float, height: float) -> str:
    kind = KIND_NAMES[node.kind]
    parts = [
        f'<g class="node {kind}" data-line="{node.line}">',
        f'<rect x="{_f(x)}" y="{_f(y)}" width="{_f(width)}" height="{_f(height)}" rx="6" '
        f'fill="{KIND_COLOURS[node.kind]}" stroke="#555555"/>',
    ]
    if node.subtree_id is not None:  # a second border, as Graphviz's peripheries=2
        parts.append(
            f'<rect x="{_f(x + 3)}" y="{_f(y + 3)}" width="{_f(width - 6)}" '
            f'height="{_f(height - 6)}" rx="4" fill="none" stroke="#555555" stroke-width="0.6"/>'
        )
    baseline = y + PAD_Y + 12
    parts.append(
        f'<text x="{_f(x + width / 2)}" y="{_f(baseline)}" text-anchor="middle" '
        f'font-weight="bold">{escape(clip(node.title))}</text>'
    )
    line_y = y + PAD_Y + TITLE_HEIGHT + 11
    for line in node.detail_lines():
        parts.append(
            f'<text x="{_f(x + PAD_X)}" y="{_f(line_y)}" font-size="11" '
            f'fill="#333333">{escape(clip(line))}</text>'
        )
        line_y += LINE_HEIGHT
    parts.append("</g>")
    return "".join(parts)
