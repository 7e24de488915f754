"""Fuzzing the loader and the runtime with XML: valid documents of built-in nodes with random
attributes, and corruptions of them (byte flips, truncations, insertions, deletions).

Each example is loaded with ``BehaviorTreeFactory().create_tree_from_text`` and, when it
loads, run on asyncio (debug mode) and on trio: ticked a few times inside ``async with tree``
(or run by ``tick_while_running`` for a few milliseconds, then cancelled), bounded by
``anyio.fail_after``. It must end in success or an aiobt error whose causes are aiobt errors
too; the scope must leave no task behind and every node IDLE. The tests are synchronous and
start one event loop per backend and example, so that each generated document serves both
backends (generation is most of the cost). ``DEFAULT_EXAMPLES`` fixed examples by default,
``SLOW_EXAMPLES`` fresh ones in the ``_slow`` twins (``pytest -m slow``).
"""

from __future__ import annotations

import warnings
from typing import Any

import anyio
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import aiobt
from aiobt import NodeStatus

from ._strategies import corrupted_documents, tree_documents
from ._support import SLOW_TIMEOUT, assert_aiobt_error, fuzz_default, fuzz_slow, run_briefly

#: How an example is driven: (ticks of tick_once, or None) and (a tick_while_running window).
_DRIVES = st.one_of(
    st.tuples(st.integers(1, 4), st.none()),
    st.tuples(st.just(0), st.sampled_from([0.0, 0.002, 0.01])),
)
_BACKENDS: list[tuple[str, dict[str, Any]]] = [("asyncio", {"debug": True}), ("trio", {})]


async def _load_and_run(xml: str, ticks: int, window: float | None) -> str:
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    try:
        return await run_briefly(tree, ticks, window)
    except Exception as error:
        assert_aiobt_error(error)
        return type(error).__name__


def check_document(xml: str, drive: tuple[int, float | None]) -> None:
    # A corrupted document may lose its BTCPP_format: the only warnings allowed are aiobt's.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _check_document(xml, drive)
    for warning in caught:
        assert issubclass(warning.category, aiobt.LoadWarning), warning
        assert str(warning.message).startswith("line "), warning


def _check_document(xml: str, drive: tuple[int, float | None]) -> None:
    try:
        aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    except Exception as error:
        assert_aiobt_error(error)
        event(f"load: {type(error).__name__}")
        return
    ticks, window = drive
    for backend, options in _BACKENDS:
        outcome = anyio.run(
            _load_and_run, xml, ticks, window, backend=backend, backend_options=options
        )
        event(f"{backend}: {outcome}")


@fuzz_default
@given(tree_documents(), _DRIVES)
def test_valid_documents(xml: str, drive: tuple[int, float | None]) -> None:
    check_document(xml, drive)


@fuzz_default
@given(corrupted_documents(), _DRIVES)
def test_corrupted_documents(xml: str, drive: tuple[int, float | None]) -> None:
    check_document(xml, drive)


@pytest.mark.slow
@pytest.mark.timeout(SLOW_TIMEOUT)
@fuzz_slow
@given(tree_documents(), _DRIVES)
def test_valid_documents_slow(xml: str, drive: tuple[int, float | None]) -> None:
    check_document(xml, drive)


@pytest.mark.slow
@pytest.mark.timeout(SLOW_TIMEOUT)
@fuzz_slow
@given(corrupted_documents(), _DRIVES)
def test_corrupted_documents_slow(xml: str, drive: tuple[int, float | None]) -> None:
    check_document(xml, drive)


# --------------------------------------------------------------------------------------------
# Found by fuzzing


@pytest.mark.parametrize(
    "body",
    [
        '<Repeat num_cycles="-1"><AlwaysSuccess/></Repeat>',
        '<Repeat num_cycles="-1"><AsyncFallback><AlwaysSuccess/></AsyncFallback></Repeat>',
        '<Repeat num_cycles="-1"><Timeout msec="1"><AlwaysSuccess/></Timeout></Repeat>',
    ],
    ids=["repeat", "repeat-async-fallback", "repeat-timeout"],
)
async def test_tick_once_returns_when_every_tick_asks_for_another(body: str) -> None:
    """Found by fuzzing: BT.CPP's tickOnce never returns here; aiobt's re-ticks are bounded
    (docs/differences.md)."""
    tree = aiobt.BehaviorTreeFactory().create_tree_from_text(
        f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>'
    )
    async with tree:
        # A bound against hanging, not a speed check: 10,000 re-ticks take milliseconds on
        # an idle machine, and CI machines are shared.
        with anyio.fail_after(10):
            assert await tree.tick_once() is NodeStatus.RUNNING
