"""Differential tests: the same XML and scripted leaves on aiobt and on BehaviorTree.CPP
4.8.2 (behaviortreepy), for every decorator where timing plays no part.

Each case compares the statuses of every tick step and the counters of every scripted leaf
(starts/runs/halts of actions, ticks of conditions). Where aiobt differs on purpose, or
4.8.2 differs from 4.10, the case carries aiobt's expected result and the reason, and the
oracle's own result is pinned too, so that a new oracle release that changes it is noticed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pytest

from aiobt import NodeStatus

from ._helpers import (
    FAILURE,
    RUNNING,
    SUCCESS,
    Counters,
    LeafSpecs,
    RunStep,
    run_aiobt,
    run_oracle,
    wrap,
)

bt = pytest.importorskip("behaviortreepy")

pytestmark = pytest.mark.oracle

Outcome = tuple[list[str], Counters]

A: LeafSpecs = {"A": ("action", [RUNNING, SUCCESS])}
A_FAIL: LeafSpecs = {"A": ("action", [RUNNING, FAILURE])}
A_FOREVER: LeafSpecs = {"A": ("action", [RUNNING])}
C_OK: LeafSpecs = {"C": ("condition", [SUCCESS])}
C_FAIL: LeafSpecs = {"C": ("condition", [FAILURE])}


def _c(*returns: NodeStatus) -> LeafSpecs:
    return {"C": ("condition", list(returns))}


def _a(*returns: NodeStatus) -> LeafSpecs:
    return {"A": ("action", list(returns))}


@dataclass(frozen=True)
class Case:
    id: str
    body: str
    leaves: LeafSpecs
    steps: Sequence[RunStep] = ("e", "e", "e")
    #: Where aiobt differs: aiobt's outcome, the oracle's, and why.
    aiobt: Outcome | None = None
    oracle: Outcome | None = None
    reason: str = ""


E3: tuple[RunStep, ...] = ("e", "e", "e")
E5: tuple[RunStep, ...] = ("e",) * 5

CASES = [
    # -- Inverter, ForceSuccess, ForceFailure, KeepRunningUntilFailure (spec §5.11, §5.14)
    Case("inverter-success", '<Inverter><C name="c"/></Inverter>', C_OK),
    Case("inverter-failure", '<Inverter><C name="c"/></Inverter>', C_FAIL),
    Case("inverter-async", '<Inverter><A name="a"/></Inverter>', A),
    Case("inverter-skipped", '<Inverter><C name="c" _skipIf="true"/></Inverter>', C_OK),
    Case("force-success-failure", '<ForceSuccess><C name="c"/></ForceSuccess>', C_FAIL),
    Case("force-success-async", '<ForceSuccess><A name="a"/></ForceSuccess>', A_FAIL),
    Case(
        "force-success-skipped", '<ForceSuccess><C name="c" _skipIf="true"/></ForceSuccess>', C_OK
    ),
    Case("force-failure-success", '<ForceFailure><C name="c"/></ForceFailure>', C_OK),
    Case("force-failure-async", '<ForceFailure><A name="a"/></ForceFailure>', A),
    Case(
        "force-failure-skipped", '<ForceFailure><C name="c" _skipIf="true"/></ForceFailure>', C_OK
    ),
    Case(
        "keep-running-success",
        '<KeepRunningUntilFailure><C name="c"/></KeepRunningUntilFailure>',
        C_OK,
        E3,
    ),
    Case(
        "keep-running-then-failure",
        '<KeepRunningUntilFailure><C name="c"/></KeepRunningUntilFailure>',
        _c(SUCCESS, SUCCESS, FAILURE),
        E3,
    ),
    Case(
        "keep-running-skipped",
        '<KeepRunningUntilFailure><C name="c" _skipIf="true"/></KeepRunningUntilFailure>',
        C_OK,
    ),
    Case(
        "keep-running-halt",
        '<KeepRunningUntilFailure><A name="a"/></KeepRunningUntilFailure>',
        A_FOREVER,
        ("o", "h", "o"),
    ),
    # -- Repeat (spec §5.12, §9.5 #61)
    Case(
        "repeat-3-exactly-once", '<Repeat num_cycles="3"><C name="c"/></Repeat>', C_OK, ("e",) * 4
    ),
    Case("repeat-3-once", '<Repeat num_cycles="3"><C name="c"/></Repeat>', C_OK, ("o", "o")),
    Case("repeat-0", '<Repeat num_cycles="0"><C name="c"/></Repeat>', C_OK, ("e", "e")),
    Case("repeat-minus-2", '<Repeat num_cycles="-2"><C name="c"/></Repeat>', C_OK, ("e", "e")),
    Case("repeat-forever", '<Repeat num_cycles="-1"><C name="c"/></Repeat>', C_OK, ("e",) * 6),
    Case(
        "repeat-async",
        '<Repeat num_cycles="2"><A name="a"/></Repeat>',
        _a(RUNNING, RUNNING, SUCCESS, RUNNING, RUNNING, SUCCESS),
        ("e",) * 6,
    ),
    Case(
        "repeat-failure",
        '<Repeat num_cycles="3"><C name="c"/></Repeat>',
        _c(SUCCESS, FAILURE, SUCCESS),
        E5,
    ),
    Case(
        "repeat-skipped",
        '<Repeat num_cycles="3"><C name="c" _skipIf="true"/></Repeat>',
        C_OK,
        ("e", "e"),
    ),
    Case(
        "repeat-halt",
        '<Repeat num_cycles="2"><A name="a"/></Repeat>',
        _a(SUCCESS, RUNNING, SUCCESS),
        ("e", "e", "h", "e", "e"),
    ),
    Case(
        "repeat-from-script",
        '<Sequence><Script code="n := 2"/><Repeat num_cycles="{n}"><C name="c"/></Repeat>'
        "</Sequence>",
        C_OK,
        ("o", "o"),
    ),
    Case(
        "repeat-skipped-in-sequence",
        '<Sequence><Repeat num_cycles="2"><C name="c" _skipIf="s"/></Repeat>'
        "<AlwaysSuccess/></Sequence>",
        C_OK,
        (("set", "s", False), "e", ("set", "s", True), "e", ("set", "s", False), "e", "e"),
    ),
    Case(
        "repeat-skipped-at-root",
        '<Repeat num_cycles="3"><C name="c" _skipIf="s"/></Repeat>',
        C_OK,
        (("set", "s", False), "e", ("set", "s", True), "e", ("set", "s", False), "e", "e"),
        aiobt=(["RUNNING", "SKIPPED", "RUNNING", "RUNNING"], {"c": {"ticks": 3}}),
        oracle=(["RUNNING", "SKIPPED", "RUNNING", "SUCCESS"], {"c": {"ticks": 3}}),
        reason="aiobt: a decorator ends IDLE after SKIPPED and its run is over (count 0); "
        "BT.CPP stays RUNNING and keeps the count",
    ),
    # -- RetryUntilSuccessful (spec §5.13, §9.5 #62)
    Case(
        "retry-3-exactly-once",
        '<RetryUntilSuccessful num_attempts="3"><C name="c"/></RetryUntilSuccessful>',
        C_FAIL,
        ("e",) * 4,
    ),
    Case(
        "retry-3-once",
        '<RetryUntilSuccessful num_attempts="3"><C name="c"/></RetryUntilSuccessful>',
        C_FAIL,
        ("o", "o"),
    ),
    Case(
        "retry-0",
        '<RetryUntilSuccessful num_attempts="0"><C name="c"/></RetryUntilSuccessful>',
        C_OK,
        ("e", "e"),
    ),
    Case(
        "retry-success",
        '<RetryUntilSuccessful num_attempts="3"><C name="c"/></RetryUntilSuccessful>',
        _c(FAILURE, SUCCESS),
        E3,
    ),
    Case(
        "retry-async",
        '<RetryUntilSuccessful num_attempts="3"><A name="a"/></RetryUntilSuccessful>',
        _a(RUNNING, FAILURE, RUNNING, SUCCESS),
        E3,
    ),
    Case(
        "retry-skipped",
        '<RetryUntilSuccessful num_attempts="3"><C name="c" _skipIf="true"/>'
        "</RetryUntilSuccessful>",
        C_OK,
        ("e", "e"),
    ),
    Case(
        "retry-halt",
        '<RetryUntilSuccessful num_attempts="2"><A name="a1"/></RetryUntilSuccessful>',
        _a(RUNNING, FAILURE, RUNNING, RUNNING, FAILURE, RUNNING, FAILURE),
        ("o", "o", "h", "o", "o", "o"),
    ),
    Case(
        "retry-reread",
        '<Sequence><Script code="n := 5"/><RetryUntilSuccessful num_attempts="{n}">'
        '<C name="c" _onFailure="n = 1"/></RetryUntilSuccessful></Sequence>',
        C_FAIL,
        ("e",),
    ),
    # -- RunOnce (spec §5.15, §9.5 #64)
    Case("run-once", '<RunOnce><C name="c"/></RunOnce>', C_FAIL),
    Case(
        "run-once-no-skip",
        '<RunOnce then_skip="false"><C name="c"/></RunOnce>',
        _c(FAILURE, SUCCESS),
    ),
    Case("run-once-async", '<RunOnce><A name="a"/></RunOnce>', A, E5),
    Case("run-once-halt", '<RunOnce><C name="c"/></RunOnce>', C_OK, ("o", "h", "o")),
    Case(
        "run-once-in-sequence",
        '<Sequence><RunOnce><C name="c"/></RunOnce><AlwaysSuccess/></Sequence>',
        C_OK,
    ),
    Case(
        "run-once-skipped",
        '<RunOnce><C name="c" _skipIf="s"/></RunOnce>',
        C_FAIL,
        (("set", "s", True), "e", ("set", "s", False), "e", "e"),
    ),
    # -- Precondition (spec §3.4)
    Case("precondition-true", '<Precondition if="1 == 1"><C name="c"/></Precondition>', C_FAIL),
    Case("precondition-false", '<Precondition if="1 == 2"><C name="c"/></Precondition>', C_OK),
    Case(
        "precondition-else-success",
        '<Precondition if="false" else="SUCCESS"><C name="c"/></Precondition>',
        C_OK,
    ),
    Case(
        "precondition-else-running",
        '<Precondition if="false" else="RUNNING"><C name="c"/></Precondition>',
        C_OK,
    ),
    Case(
        "precondition-else-skipped",
        '<Sequence><Precondition if="false" else="SKIPPED"><C name="c"/></Precondition></Sequence>',
        C_OK,
        ("e",),
    ),
    Case("precondition-async", '<Precondition if="true"><A name="a"/></Precondition>', A, E3),
    Case(
        "precondition-wait-then-run",
        '<Precondition if="ok" else="RUNNING"><C name="c"/></Precondition>',
        C_OK,
        (("set", "ok", False), "e", "e", ("set", "ok", True), "e"),
    ),
    Case(
        "precondition-checked-while-running",
        '<Precondition if="ok"><A name="a"/></Precondition>',
        _a(RUNNING, RUNNING, SUCCESS),
        (("set", "ok", True), "e", ("set", "ok", False), "e", "e", "e"),
        aiobt=(
            ["RUNNING", "FAILURE", "FAILURE", "FAILURE"],
            {"a": {"starts": 1, "runs": 0, "halts": 1}},
        ),
        oracle=(
            ["RUNNING", "RUNNING", "SUCCESS", "FAILURE"],
            {"a": {"starts": 1, "runs": 2, "halts": 0}},
        ),
        reason="the seed page: Precondition checks `if` on every tick, a false one halts the "
        "running child (BT.CPP checks it only until the child started)",
    ),
    Case(
        "precondition-halt",
        '<Precondition if="ok"><A name="a"/></Precondition>',
        A_FOREVER,
        (("set", "ok", True), "e", "h", ("set", "ok", False), "e"),
        aiobt=(["RUNNING", "FAILURE"], {"a": {"starts": 1, "runs": 0, "halts": 1}}),
        oracle=(["RUNNING", "RUNNING"], {"a": {"starts": 2, "runs": 0, "halts": 1}}),
        reason="spec README: the halt clears 'child started', so `if` is evaluated again",
    ),
    # -- LoopInt / LoopDouble / LoopString / LoopBool (spec §5.20, §9.5 #69)
    Case(
        "loop-int", '<LoopInt queue="1;2;3" value="{v}"><C name="c"/></LoopInt>', C_OK, ("e",) * 5
    ),
    Case(
        "loop-int-once",
        '<LoopInt queue="1;2;3" value="{v}"><C name="c"/></LoopInt>',
        C_OK,
        ("o",) * 5,
    ),
    Case("loop-double", '<LoopDouble queue="1.5;2" value="{v}"><C name="c"/></LoopDouble>', C_OK),
    Case("loop-string", '<LoopString queue="a;b" value="{v}"><C name="c"/></LoopString>', C_OK),
    Case("loop-bool", '<LoopBool queue="true;0" value="{v}"><C name="c"/></LoopBool>', C_OK),
    Case("loop-empty", '<LoopInt queue="" value="{v}"><C name="c"/></LoopInt>', C_OK, ("e",)),
    Case(
        "loop-if-empty-failure",
        '<LoopInt queue="1" if_empty="FAILURE" value="{v}"><C name="c"/></LoopInt>',
        C_OK,
    ),
    Case(
        "loop-child-failure",
        '<LoopInt queue="1;2;3" value="{v}"><C name="c"/></LoopInt>',
        _c(SUCCESS, FAILURE),
    ),
    Case("loop-async", '<LoopInt queue="1;2" value="{v}"><A name="a"/></LoopInt>', A, E5),
    Case("loop-skipped-child", '<LoopInt queue="1;2"><C name="c" _skipIf="true"/></LoopInt>', C_OK),
    Case(
        "loop-from-script",
        "<Sequence><Script code=\"q := '4;5'\"/>"
        '<LoopInt queue="{q}" value="{v}"><C name="c"/></LoopInt></Sequence>',
        C_OK,
    ),
    Case(
        "loop-halt",
        '<LoopInt queue="1;2;3" value="{v}"><A name="a"/></LoopInt>',
        A,
        ("e", "e", "h", "e", "e", "e"),
    ),
    Case(
        "loop-if-empty-skipped-at-root",
        '<LoopInt queue="1" if_empty="SKIPPED" value="{v}"><C name="c"/></LoopInt>',
        C_OK,
        ("e",) * 4,
        aiobt=(["RUNNING", "SKIPPED", "RUNNING", "SKIPPED"], {"c": {"ticks": 2}}),
        oracle=(["RUNNING", "SKIPPED", "SKIPPED", "SKIPPED"], {"c": {"ticks": 1}}),
        reason="aiobt: a decorator ends IDLE after SKIPPED, so the next tick starts a new "
        "run; BT.CPP stays RUNNING with its queue empty",
    ),
    # -- SkipUnlessUpdated / WaitValueUpdate (spec §5.21, §9.5 #70)
    Case(
        "skip-unless-updated",
        '<Sequence><Script code="a := 1"/>'
        '<SkipUnlessUpdated entry="a"><C name="c"/></SkipUnlessUpdated></Sequence>',
        C_OK,
    ),
    Case(
        "skip-unless-updated-missing",
        '<Fallback><SkipUnlessUpdated entry="missing"><C name="c"/></SkipUnlessUpdated>'
        "<AlwaysFailure/></Fallback>",
        C_OK,
        ("e", "e"),
    ),
    Case(
        "skip-unless-updated-once",
        '<SkipUnlessUpdated entry="{a}"><C name="c"/></SkipUnlessUpdated>',
        C_OK,
        (("set", "a", 1), "e", "e", ("set", "a", 1), "e", "e"),
    ),
    Case(
        "wait-value-update",
        '<WaitValueUpdate entry="a"><C name="c"/></WaitValueUpdate>',
        C_OK,
        ("e", "e", ("set", "a", 5), "e", "e"),
    ),
    Case(
        "wait-value-update-async",
        '<WaitValueUpdate entry="{a}"><A name="a1"/></WaitValueUpdate>',
        A,
        (("set", "a", 1), "e", "e", "e"),
    ),
    # -- Timeout without its deadline playing a part (spec §5.16)
    Case("timeout-pass-through", '<Timeout msec="100000"><A name="a"/></Timeout>', A, E3),
    Case("timeout-zero", '<Timeout msec="0"><A name="a"/></Timeout>', A_FAIL, E3),
    Case(
        "timeout-skipped",
        '<Timeout msec="100000"><C name="c" _skipIf="true"/></Timeout>',
        C_OK,
        ("e", "e"),
    ),
    Case(
        "timeout-halt", '<Timeout msec="100000"><A name="a"/></Timeout>', A_FOREVER, ("e", "h", "e")
    ),
]


def _expected(case: Case, oracle: Outcome) -> Outcome:
    if case.aiobt is None:
        return oracle
    assert oracle == case.oracle, f"the oracle changed: {oracle} (pinned {case.oracle})"
    return case.aiobt


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
async def test_decorator_matches_btcpp(case: Case) -> None:
    xml = wrap(case.body)
    oracle = run_oracle(xml, case.leaves, case.steps)
    assert await run_aiobt(xml, case.leaves, case.steps) == _expected(case, oracle), case.reason
