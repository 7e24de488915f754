"""A tidy top-down layout of a tree of boxes, in pure Python (no Graphviz needed).

Each subtree gets a horizontal band as wide as its box or its children's bands side by side,
whichever is wider; a box is centred over its band; rows are as tall as their tallest box.
Bands never overlap, so an expanded SubTree's frame (its band, padded) never covers a box of
another branch. Everything is iterative: a 5,000-deep chain lays out without recursion.
"""

from __future__ import annotations

__all__ = ("Box", "Frame", "Layout", "layout")

from dataclasses import dataclass, field
from typing import Final

from .graph import DrawNode

#: Monospace metrics at 12 px (DejaVu Sans Mono's advance is 0.602 em).
CHAR_WIDTH: Final = 7.3
LINE_HEIGHT: Final = 15.0
TITLE_HEIGHT: Final = 17.0
PAD_X: Final = 10.0
PAD_Y: Final = 7.0
H_GAP: Final = 18.0
V_GAP: Final = 44.0
#: Space between an expanded SubTree's frame and what it holds; its label sits in the top.
FRAME_PAD: Final = 10.0
FRAME_LABEL: Final = 14.0
MAX_TEXT: Final = 60  # characters of a line drawn; longer ones are cut with an ellipsis


def clip(text: str) -> str:
    return text if len(text) <= MAX_TEXT else text[: MAX_TEXT - 1] + "\u2026"


@dataclass(eq=False)
class Box:
    """Where one node is drawn: top-left corner and size."""

    node: DrawNode
    x: float = 0.0
    y: float = 0.0
    width: float = 0.0
    height: float = 0.0
    depth: int = 0


@dataclass(eq=False)
class Frame:
    """The dashed frame around an expanded SubTree's tree."""

    label: str
    x: float
    y: float
    width: float
    height: float


@dataclass
class Layout:
    """Boxes in pre-order, frames, and the size of the whole picture."""

    boxes: list[Box] = field(default_factory=list)
    frames: list[Frame] = field(default_factory=list)
    width: float = 0.0
    height: float = 0.0


def _size(node: DrawNode) -> tuple[float, float]:
    lines = [node.title, *node.detail_lines()]
    width = max(len(clip(line)) for line in lines) * CHAR_WIDTH + 2 * PAD_X
    height = TITLE_HEIGHT + LINE_HEIGHT * (len(lines) - 1) + 2 * PAD_Y
    return width, height


def layout(root: DrawNode) -> Layout:
    """Place every box of the tree under ``root``."""
    order: list[Box] = []  # pre-order
    parent_of: dict[int, Box] = {}
    box_of: dict[int, Box] = {}
    stack: list[tuple[DrawNode, int]] = [(root, 0)]
    while stack:
        node, depth = stack.pop()
        width, height = _size(node)
        box = Box(node, width=width, height=height, depth=depth)
        box_of[id(node)] = box
        order.append(box)
        for child in node.children:
            parent_of[id(child)] = box
        stack.extend((child, depth + 1) for child in reversed(node.children))

    # Bands, children first (reverse pre-order visits every child before its parent).
    band: dict[int, float] = {}
    framed: dict[int, int] = {}  # how many frames wrap a box's band on its own left and right
    for box in reversed(order):
        node = box.node
        inner = sum(band[id(c)] for c in node.children) + H_GAP * max(0, len(node.children) - 1)
        own = max(box.width, inner)
        if id(node) in parent_of and parent_of[id(node)].node.expanded:
            own += 2 * FRAME_PAD
            framed[id(node)] = 1
        band[id(node)] = own

    rows: dict[int, float] = {}
    for box in order:
        rows[box.depth] = max(rows.get(box.depth, 0.0), box.height)
    tops: dict[int, float] = {}
    y = FRAME_PAD + FRAME_LABEL
    for depth in range(len(rows)):
        tops[depth] = y
        y += rows[depth] + V_GAP

    # Positions, parents first: each box centred in its band, its children's bands centred
    # under it.
    left: dict[int, float] = {id(root): 0.0}
    for box in order:
        node = box.node
        start = left[id(node)]
        width = band[id(node)]
        pad = FRAME_PAD if id(node) in framed else 0.0
        box.x = start + (width - box.width) / 2
        box.y = tops[box.depth]
        inner = sum(band[id(c)] for c in node.children) + H_GAP * max(0, len(node.children) - 1)
        x = start + pad + (width - 2 * pad - inner) / 2
        for child in node.children:
            left[id(child)] = x
            x += band[id(child)] + H_GAP

    result = Layout(boxes=order)
    bottoms: dict[int, float] = {}
    for box in reversed(order):
        bottom = box.y + box.height
        for child in box.node.children:
            bottom = max(bottom, bottoms[id(child)])
        if box.node.expanded:
            child = box.node.children[0]
            child_box = box_of[id(child)]
            bottom += FRAME_PAD
            result.frames.append(
                Frame(
                    box.node.subtree_id or "",
                    left[id(child)],
                    child_box.y - FRAME_PAD - FRAME_LABEL,
                    band[id(child)],
                    bottom - (child_box.y - FRAME_PAD - FRAME_LABEL),
                )
            )
        bottoms[id(box.node)] = bottom
    result.frames.reverse()  # outer frames first, so inner ones are drawn over them
    result.width = band[id(root)]
    result.height = bottoms[id(root)] + FRAME_PAD
    return result
