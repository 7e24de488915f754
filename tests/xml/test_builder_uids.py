"""Node UIDs and full paths as BT.CPP 4.10 assigns them (golden uids.txt): uint16 from 1,
depth-first pre-order with each SubTree expanded where it appears; ``tree.subtrees`` lists
one entry per instance, in creation order, each with its nodes."""

from __future__ import annotations

import aiobt
from aiobt.loggers.node_table import nodes_from_tree_xml
from aiobt.testing import wrap_main
from tests.golden import golden, probe_tree


def _uids_txt(tree: aiobt.Tree) -> str:
    """The probe's uids.txt format."""
    lines: list[str] = []
    for info in tree.subtrees:
        lines.append(f"subtree instance_name='{info.instance_name}' tree_ID='{info.tree_id}'")
        lines.extend(
            f"  uid={node.uid} reg={node.registration_id} name='{node.name}' "
            f"fullPath='{node.full_path}'"
            for node in info.nodes
        )
    return "\n".join(lines) + "\n"


def test_uids_and_paths_match_btcpp() -> None:
    assert _uids_txt(probe_tree()) == golden("uids.txt")


def test_paths_rebuilt_from_btcpp_xml_match_its_nodes() -> None:
    """What a log reader rebuilds from BT.CPP's FULLTREE XML is BT.CPP's own table."""
    nodes = nodes_from_tree_xml(golden("groot_fulltree.xml"))
    tree = probe_tree()
    assert {uid: (n.name, n.path, n.registration_id) for uid, n in nodes.items()} == {
        node.uid: (node.name, node.full_path, node.registration_id)
        for info in tree.subtrees
        for node in info.nodes
    }


def test_subtree_named_like_its_id_gets_the_uid_suffix_on_the_node_only() -> None:
    """<SubTree ID="S" name="S"/>: the instance is "S", its node "S::<uid>" (BT.CPP)."""
    xml = (
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<BehaviorTree ID="Main"><Sequence><SubTree ID="S" name="S"/></Sequence></BehaviorTree>'
        '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree></root>'
    )
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    subtree_node = tree.subtrees[0].nodes[1]
    assert (subtree_node.name, subtree_node.full_path) == ("S", "S::2")
    assert tree.subtrees[1].instance_name == "S"
    assert tree.subtrees[1].nodes[0].full_path == "S/AlwaysSuccess::3"


def test_uids_count_from_one_in_pre_order() -> None:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        wrap_main("<Sequence><Inverter><AlwaysFailure/></Inverter><AlwaysSuccess/></Sequence>")
    )
    assert [(n.uid, n.full_path) for n in tree.iter_nodes()] == [
        (1, "Sequence::1"),
        (2, "Inverter::2"),
        (3, "AlwaysFailure::3"),
        (4, "AlwaysSuccess::4"),
    ]
