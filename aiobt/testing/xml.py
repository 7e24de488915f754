"""``wrap_main``: a tree body written inline becomes a whole BehaviorTree.CPP 4 document."""

from __future__ import annotations

__all__ = ("MAIN_TREE_ID", "wrap_main")

from typing import Final

#: The ID ``wrap_main`` gives the main tree.
MAIN_TREE_ID: Final = "MainTree"


def wrap_main(body: str, *subtrees: str, main_tree_id: str = MAIN_TREE_ID) -> str:
    """A ``<root BTCPP_format="4">`` document whose main tree is ``body``.

    Args:
        body: the XML of the main tree's root node (``"<Sequence>...</Sequence>"``).
        *subtrees: further complete ``<BehaviorTree ID="...">...</BehaviorTree>`` elements,
            appended as they are.
        main_tree_id: the main tree's ID, also given as ``main_tree_to_execute``.

    Returns:
        The document, for ``create_tree_from_text``.

    Example::

        wrap_main('<SubTree ID="Sub"/>', '<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>')
    """
    return (
        f'<root BTCPP_format="4" main_tree_to_execute="{main_tree_id}">'
        f'<BehaviorTree ID="{main_tree_id}">{body}</BehaviorTree>'
        f"{''.join(subtrees)}</root>"
    )
