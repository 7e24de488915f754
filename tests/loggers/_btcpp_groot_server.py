"""BT.CPP 4.8.2 with its Groot2Publisher in a process of its own, driven line by line on
stdin (``tick`` -> prints the status; ``quit``). A breakpoint blocks behaviortreepy's tick
while holding the GIL, so it cannot share a process with the test's event loop."""

from __future__ import annotations

import sys

import behaviortreepy as bt

from tests.loggers.test_groot2_publisher import XML


def main() -> None:
    port = int(sys.argv[1])
    running = bt.NodeStatus.RUNNING
    factory = bt.BehaviorTreeFactory()
    factory.register_simple_stateful_action(
        "Work", lambda node: running, lambda node: running, lambda node: None
    )
    factory.register_behavior_tree_from_text(XML)
    tree = factory.create_tree("MainTree")
    publisher = bt.Groot2Publisher(tree, port)
    print("ready", flush=True)
    for line in sys.stdin:
        command = line.strip()
        if command == "tick":
            print(str(tree.tick_exactly_once()).rsplit(".", 1)[-1], flush=True)
        elif command == "quit":
            break
    del publisher


if __name__ == "__main__":
    main()
