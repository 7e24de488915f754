"""Cost of creating trees in aiobt and BT.CPP (behaviortreepy), in one run.

Rows:
  create_tree/49      ``create_tree()`` of a registered 49-node tree: a mission over four
                      SubTrees (two instances of one, with remapped ports), Scripts,
                      ``_skipIf``/``_successIf``/``_while`` pre-conditions and ``_post``/
                      ``_onSuccess`` post-conditions, decorators and a TreeNodesModel;
                      repeated, best of several rounds.
  from_text/10k       ``create_tree_from_text()`` of a 10,000-node tree, a text never seen
                      before (every round's text differs by a comment): parse, check, build.
  from_text/10k/seen  the same text again (aiobt keeps its parsed document and the tree's
                      plan; BT.CPP parses it again, as it always does).

The leaves are built-in nodes and Python actions without ports (behaviortreepy registers
Python actions without ports), the same in both engines. Prints µs per tree and the ratios;
``--json PATH`` writes the rows as a JSON list of ``{"name", "aiobt", "peer", "peer_name",
"unit", "ratio"}`` (``peer`` and ``ratio`` are null without behaviortreepy).

Run: ``python benchmarks/bench_create.py [--json rows.json]``.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from typing import Any

from _rows import json_path, report, rows

import aiobt

ROUNDS = 7  # best of ROUNDS

MISSION = """<root BTCPP_format="4" main_tree_to_execute="Mission">
  <BehaviorTree ID="Mission">
    <Sequence name="mission">
      <Script code="battery := 100; attempts := 0; state := 'start'"/>
      <SetBlackboard output_key="home" value="dock"/>
      <SubTree ID="GoTo" name="to_pick" target="{pick}" speed="0.5"/>
      <SubTree ID="Pick" object="{item}" _skipIf="battery &lt; 10"/>
      <SubTree ID="GoTo" name="to_drop" target="{drop}" speed="1.0"/>
      <Fallback name="place">
        <Sequence _successIf="state == 'placed'">
          <Check _skipIf="attempts &gt; 3"/>
          <Act _post="state := 'placed'"/>
        </Sequence>
        <ForceSuccess><Act _onSuccess="attempts += 1"/></ForceSuccess>
      </Fallback>
      <SubTree ID="Report" _autoremap="true"/>
      <Precondition if="battery &gt; 5" else="FAILURE"><Act/></Precondition>
      <Script code="state := 'done'" _skipIf="state == 'done'"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="GoTo">
    <Sequence>
      <Script code="goal := target; tries := 0"/>
      <RetryUntilSuccessful num_attempts="3">
        <Fallback>
          <Check _skipIf="speed &gt; 2.0"/>
          <Sequence>
            <Act _post="tries += 1"/>
            <Inverter><Check/></Inverter>
          </Sequence>
        </Fallback>
      </RetryUntilSuccessful>
      <Act _while="tries &lt; 5" _onSuccess="at := goal"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Pick">
    <Sequence>
      <Check _skipIf="object == ''"/>
      <Repeat num_cycles="2"><Act _post="grips := 1"/></Repeat>
      <Fallback>
        <Check/>
        <Act/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Report">
    <Sequence>
      <Script code="report := state + ' at ' + home"/>
      <Act _skipIf="battery &gt; 50"/>
      <Fallback><Check _skipIf="report == ''"/><Act _post="reported := true"/></Fallback>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="GoTo">
      <input_port name="target"/>
      <input_port name="speed" default="0.3"/>
    </SubTree>
    <SubTree ID="Pick"><input_port name="object"/></SubTree>
  </TreeNodesModel>
</root>"""
MISSION_NODES = 49


def _big_text(nodes: int, tag: str = "") -> str:
    """A tree of ``nodes`` nodes: a Sequence of Sequences of 99 leaves, some with scripts."""
    groups = (nodes - 1) // 100
    leaves = ("<AlwaysSuccess/>" * 9 + '<Act _skipIf="false"/>') * 9 + "<AlwaysSuccess/>" * 9
    body = "".join(f"<Sequence>{leaves}</Sequence>" for _ in range(groups))
    return (
        f'<root BTCPP_format="4"><!-- {tag} --><BehaviorTree ID="Big"><Sequence>{body}'
        "</Sequence></BehaviorTree></root>"
    )


BIG_NODES = 10_000 + 1  # 100 groups of (1 + 99) nodes, and the root


def _best(runs: dict[str, Callable[[], object]], rounds: int = ROUNDS) -> dict[str, float]:
    """Best µs of one call of each run over ``rounds`` rounds, the runs taking turns in each
    round (the machine's load then weighs on both engines alike). A run that lasts less
    than 0.05 s is repeated within a round."""
    repeat = {name: _repeat_for(run, 0.05) for name, run in runs.items()}
    best = dict.fromkeys(runs, float("inf"))
    gc.collect()
    for _ in range(rounds):
        for name, run in runs.items():
            start = time.perf_counter()
            for _ in range(repeat[name]):
                run()
            best[name] = min(best[name], (time.perf_counter() - start) / repeat[name])
    return {name: seconds * 1e6 for name, seconds in best.items()}


def _repeat_for(run: Callable[[], object], seconds: float) -> int:
    start = time.perf_counter()
    run()
    return max(1, int(seconds / max(time.perf_counter() - start, 1e-9)))


class _Engine:
    """The rows of one engine: ``factory()`` makes a factory with the leaves registered;
    ``count(tree)`` is the number of nodes of a tree, where the engine tells."""

    def __init__(self, factory: Callable[[], Any], count: Callable[[Any], int] | None) -> None:
        self.factory = factory
        self.count = count

    def row(self, name: str) -> Callable[[], object]:
        """The run of row ``name``, set up (each row alone: the trees of one row do not
        weigh on the garbage collections of another)."""
        if name == "create_tree/49":
            mission = self.factory()
            mission.register_behavior_tree_from_text(MISSION)
            self._check(mission.create_tree("Mission"), MISSION_NODES)
            return lambda: mission.create_tree("Mission")
        if name == "from_text/10k":
            counter = iter(range(10**9))
            return lambda: self.factory().create_tree_from_text(
                _big_text(BIG_NODES, str(next(counter)))
            )
        seen_text = _big_text(BIG_NODES, "seen")
        seen = self.factory()
        self._check(seen.create_tree_from_text(seen_text), BIG_NODES)
        return lambda: seen.create_tree_from_text(seen_text)

    def _check(self, tree: Any, nodes: int) -> None:
        if self.count is not None:
            assert self.count(tree) == nodes


ROWS = ("create_tree/49", "from_text/10k", "from_text/10k/seen")


def _aiobt_factory() -> aiobt.BehaviorTreeFactory:
    factory = aiobt.BehaviorTreeFactory()
    factory.register_simple_action("Act", lambda node: aiobt.NodeStatus.SUCCESS)
    factory.register_simple_condition("Check", lambda node: aiobt.NodeStatus.SUCCESS)
    return factory


def _btcpp_factory() -> Any:
    import behaviortreepy as bt

    factory = bt.BehaviorTreeFactory()
    success = bt.NodeStatus.SUCCESS
    factory.register_simple_action("Act", lambda node: success)
    factory.register_simple_condition("Check", lambda node: success)
    return factory


def measure() -> tuple[dict[str, float], dict[str, float] | None]:
    """µs per row of aiobt, and of BT.CPP (None without behaviortreepy), in one run."""
    ours = _Engine(_aiobt_factory, lambda tree: sum(1 for _ in tree.iter_nodes()))
    try:
        _btcpp_factory()
    except ImportError:
        return {name: _best({name: ours.row(name)})[name] for name in ROWS}, None
    theirs = _Engine(_btcpp_factory, None)
    mine: dict[str, float] = {}
    peer: dict[str, float] = {}
    for name in ROWS:
        best = _best({"aiobt": ours.row(name), "peer": theirs.row(name)})
        mine[name], peer[name] = best["aiobt"], best["peer"]
    return mine, peer


def main() -> None:
    path = json_path(__doc__.splitlines()[0])
    table = rows(*measure(), unit=lambda name: "µs")
    report("µs per tree (lower is better); ratio = aiobt / BT.CPP", table, path)


if __name__ == "__main__":
    main()
