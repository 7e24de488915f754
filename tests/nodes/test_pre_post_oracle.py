"""Differential tests of every pre- and post-condition: the same XML on aiobt and on
BehaviorTree.CPP 4.8.2 (behaviortreepy), statuses per tick and the whole root blackboard
compared (the runners of ``tests/nodes/actions/test_leaf_oracle.py``).

The trees use built-in nodes only; ``KeepRunningUntilFailure`` over ``AlwaysSuccess`` is a
node that stays RUNNING, and a ``Script`` in a ``ReactiveSequence`` changes the blackboard on
every tick, so ``_while`` and ``_onHalted`` are exercised on a RUNNING node. No case ends
with a RUNNING node that has an ``_onHalted``: aiobt halts what still runs when the tree's
scope closes, before the snapshot, and BT.CPP only when the tree is destroyed.
"""

from __future__ import annotations

from typing import Any

import pytest

from tests.nodes.actions.test_leaf_oracle import Case, _same, run_aiobt, run_oracle

pytestmark = [pytest.mark.anyio, pytest.mark.oracle]

#: A node that stays RUNNING.
RUNNER = "<KeepRunningUntilFailure {attrs}><AlwaysSuccess/></KeepRunningUntilFailure>"


def running(attrs: str) -> str:
    return RUNNER.format(attrs=attrs)


def each_tick(code: str, node: str) -> str:
    """``code`` runs at the start of every tick, then ``node`` is ticked."""
    return f'<ReactiveSequence><Script code="{code}"/>{node}</ReactiveSequence>'


ALL_POST = '_onSuccess="a:=1" _onFailure="c:=3" _post="b:=2"'

CASES = [
    # -- pre-conditions decide, and post-conditions still run on their result
    Case("success-if", f'<AlwaysFailure _successIf="true" {ALL_POST}/>'),
    Case("failure-if", f'<AlwaysSuccess _failureIf="true" {ALL_POST}/>'),
    Case("skip-if-runs-no-post", f'<AlwaysSuccess _skipIf="true" {ALL_POST} _onHalted="d:=4"/>'),
    Case("skip-if-false-ticks", f'<AlwaysFailure _skipIf="false" {ALL_POST}/>'),
    Case("while-false-at-idle", f'<AlwaysSuccess _while="false" {ALL_POST}/>'),
    Case("while-true-at-idle", f'<AlwaysSuccess _while="true" {ALL_POST}/>'),
    # -- their order: _failureIf, _successIf, _skipIf, _while
    Case("failure-before-success", '<AlwaysSuccess _failureIf="true" _successIf="true"/>'),
    Case("success-before-skip", '<AlwaysFailure _skipIf="true" _successIf="true"/>'),
    Case("failure-before-skip", '<AlwaysSuccess _skipIf="true" _failureIf="true"/>'),
    Case("while-after-failure-if", '<AlwaysSuccess _while="false" _failureIf="false"/>'),
    # -- truthiness of the condition's value
    Case("skip-if-double", '<AlwaysFailure _skipIf="2.5"/>'),
    Case("skip-if-zero", '<AlwaysFailure _skipIf="0"/>'),
    # (an error in a pre-condition is attributed to the parent: a Sequence here)
    Case("skip-if-int-two", '<Sequence><AlwaysFailure _skipIf="2"/></Sequence>'),
    Case("skip-if-string", "<Sequence><AlwaysFailure _skipIf=\"'abc'\"/></Sequence>"),
    Case("skip-if-unknown-variable", '<Sequence><AlwaysFailure _skipIf="nope"/></Sequence>'),
    Case("skip-if-from-blackboard", '<AlwaysFailure _skipIf="!door"/>', initial={"door": 0}),
    # -- post-conditions: which runs, and in which order
    Case("post-after-on-success", '<AlwaysSuccess _onSuccess="x:=1" _post="x:=x+10"/>'),
    Case("post-after-on-failure", '<AlwaysFailure _onFailure="x:=1" _post="x:=x+10"/>'),
    Case(
        "post-on-a-sequence",
        f"<Sequence {ALL_POST}><AlwaysSuccess/><AlwaysSuccess/></Sequence>",
    ),
    Case("post-script-error", '<Sequence><AlwaysSuccess _onSuccess="x = 1"/></Sequence>'),
    Case(
        "issue539-retry-counts-every-failure",
        '<RetryUntilSuccessful num_attempts="5">'
        '<AlwaysFailure _onFailure="x += 1" _post="y += 1"/></RetryUntilSuccessful>',
        ticks=5,
        initial={"x": 0, "y": 0},
    ),
    Case("post-not-run-while-running", running('_post="p:=1" _onSuccess="s:=1"'), ticks=2),
    # -- only _while is checked while RUNNING; it halts the node (then _onHalted, not _post)
    Case(
        "while-halts-a-running-node",
        each_tick("n := n + 1", running('_while="n &lt; 3" _onHalted="h := n" _post="p:=1"')),
        ticks=4,
        initial={"n": 0},
    ),
    Case(
        "skip-if-ignored-while-running",
        each_tick("n := n + 1", running('_skipIf="n &gt; 1"')),
        ticks=3,
        initial={"n": 0},
    ),
    Case(
        "success-if-ignored-while-running",
        each_tick("n := n + 1", running('_successIf="n &gt; 1" _onSuccess="s:=1"')),
        ticks=3,
        initial={"n": 0},
    ),
    Case(
        "failure-if-ignored-while-running",
        each_tick("n := n + 1", running('_failureIf="n &gt; 1"')),
        ticks=3,
        initial={"n": 0},
    ),
    # -- _onHalted when a parent halts a RUNNING child (BT.CPP Issue601: no _post on halt)
    Case(
        "on-halted-by-parallel-failure",
        "<Parallel>" + running('_onHalted="h:=1" _post="p:=1"') + "<AlwaysFailure/></Parallel>",
    ),
    Case(
        "on-halted-by-reactive-sequence",
        each_tick(
            "n := n + 1",
            '<ReactiveSequence><ScriptCondition code="n &lt; 3"/>'
            + running('_onHalted="h := n"')
            + "</ReactiveSequence>",
        ),
        ticks=3,
        initial={"n": 0},
    ),
    Case("on-halted-not-run-when-completed", '<AlwaysSuccess _onHalted="h:=1"/>', ticks=2),
    # -- pre-conditions of a node are evaluated in its own blackboard scope
    Case(
        "conditions-on-a-skipped-child-of-a-sequence",
        '<Sequence><AlwaysSuccess _skipIf="true"/><AlwaysFailure _onFailure="f:=1"/></Sequence>',
    ),
]


@pytest.fixture(scope="module")
def bt() -> Any:
    return pytest.importorskip("behaviortreepy")


@pytest.mark.parametrize("pre_post_case", CASES, ids=[c.id for c in CASES])
async def test_pre_post_conditions_match_btcpp(bt: Any, pre_post_case: Case) -> None:
    case = pre_post_case
    mine = await run_aiobt(case)
    theirs = run_oracle(bt, case)
    if case.aiobt is None:
        assert _same(mine, theirs), f"aiobt {mine} != BT.CPP 4.8.2 {theirs}"
    else:
        assert case.oracle is not None
        assert _same(theirs, case.oracle), f"the oracle changed: {theirs} ({case.reason})"
        assert _same(mine, case.aiobt), f"aiobt {mine} != {case.aiobt} ({case.reason})"
