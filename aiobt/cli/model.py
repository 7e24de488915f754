"""``aiobt model``: the TreeNodesModel XML of your nodes, for Groot2's palette."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
from typing import Final

from ._common import EXIT_OK, add_nodes_argument, new_factory, write_output

HELP: Final = "write the TreeNodesModel XML of your nodes (Groot2's palette)"
DESCRIPTION: Final = (
    "Write the <TreeNodesModel> of the node types --nodes registers, sorted by ID, as "
    "BT.CPP's writeTreeNodesModelXML does: import it in Groot2 to get them in its palette. "
    "The built-in nodes only with --include-builtin."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_nodes_argument(parser, required=True)
    parser.add_argument(
        "--include-builtin",
        action="store_true",
        help="the built-in nodes too (Groot2 knows them already)",
    )
    parser.add_argument("-o", "--output", metavar="PATH", help="write here instead of stdout")


def run(args: argparse.Namespace) -> int:
    factory, _ = new_factory(args.nodes)
    text = factory.write_tree_nodes_model_xml(args.include_builtin)
    write_output(text if text.endswith("\n") else text + "\n", args.output)
    return EXIT_OK
