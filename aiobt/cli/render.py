"""``aiobt render``: a picture of a tree."""

from __future__ import annotations

__all__ = ("DESCRIPTION", "HELP", "add_arguments", "run")

import argparse
from typing import Final

from ..check.models import register_models
from ..errors import XMLError
from ..render import FORMATS, GraphvizError, build_graph, default_tree_id, render
from ..xml.reader import read_file
from ._common import EXIT_OK, CommandError, add_nodes_argument, new_factory, write_output

HELP: Final = "draw a tree as Mermaid, Graphviz DOT or SVG"
DESCRIPTION: Final = (
    "Draw a tree with its node kinds, ports and pre/post conditions. SVG is laid out by "
    "Graphviz's dot when it is installed (--engine auto), else by aiobt itself."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="a BT.CPP 4 XML file")
    parser.add_argument("--tree", metavar="ID", help="the tree to draw (default: the main tree)")
    parser.add_argument("--format", choices=FORMATS, default="mermaid", help="default: mermaid")
    parser.add_argument(
        "--subtrees",
        choices=("expand", "collapse"),
        default="expand",
        help="draw each SubTree's tree inside it (expand, the default) or as one box",
    )
    parser.add_argument(
        "--engine",
        choices=("auto", "builtin", "graphviz"),
        default="auto",
        help="SVG layout: Graphviz when installed (auto), aiobt's own, or Graphviz",
    )
    parser.add_argument("-o", "--output", metavar="PATH", help="write here instead of stdout")
    add_nodes_argument(parser)


def run(args: argparse.Namespace) -> int:
    factory, registered = new_factory(args.nodes)
    try:
        document = read_file(args.file, limits=factory.reader_limits)
    except XMLError as error:
        raise CommandError(str(error)) from None
    if not registered:
        register_models(factory, [document])
    tree_id = args.tree if args.tree is not None else default_tree_id(document)
    if tree_id is None or document.tree(tree_id) is None:
        known = ", ".join(document.tree_ids) or "none"
        raise CommandError(f"{args.file}: no tree {tree_id!r} (its trees: {known})")
    root = build_graph(document, factory, tree_id, expand=args.subtrees == "expand")
    try:
        text = render(root, args.format, title=tree_id, engine=args.engine)
    except GraphvizError as error:
        raise CommandError(f"{error} (use --engine builtin)") from None
    write_output(text, args.output)
    return EXIT_OK
