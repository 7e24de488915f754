"""Colours of the node kinds, shared by every output format."""

from __future__ import annotations

__all__ = ("KIND_COLOURS", "KIND_NAMES")

from typing import Final

from ..status import NodeType

#: Fill colour of each kind of box (the border is a darker shade chosen per format).
KIND_COLOURS: Final = {
    NodeType.CONTROL: "#d6e6ff",
    NodeType.DECORATOR: "#eadcff",
    NodeType.ACTION: "#d9f2dc",
    NodeType.CONDITION: "#fff1c2",
    NodeType.SUBTREE: "#ffdcc7",
    NodeType.UNDEFINED: "#e6e6e6",
}

#: CSS class (and legend) name of each kind.
KIND_NAMES: Final = {
    NodeType.CONTROL: "control",
    NodeType.DECORATOR: "decorator",
    NodeType.ACTION: "action",
    NodeType.CONDITION: "condition",
    NodeType.SUBTREE: "subtree",
    NodeType.UNDEFINED: "unknown",
}
