"""Fuzzing the loader and the runtime with XML: valid documents of built-in nodes with random
attributes, and corruptions of them (byte flips, truncations, insertions, deletions).

Each example is loaded with ``BehaviorTreeFactory().create_tree_from_text`` and, when it
loads, ticked a few times inside ``async with tree`` (or run by ``tick_while_running`` for a
few milliseconds, then cancelled), bounded by ``anyio.fail_after``. It must end in success
or an aiobt error whose causes are aiobt errors too; the scope must leave no task behind and
every node IDLE. ``DEFAULT_EXAMPLES`` fixed examples per backend by default,
``SLOW_EXAMPLES`` fresh ones in the ``_slow`` twins (``pytest -m slow``).
"""

from __future__ import annotations

import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import aiobt

from ._strategies import corrupted_documents, tree_documents
from ._support import SLOW_TIMEOUT, assert_aiobt_error, fuzz_default, fuzz_slow, run_briefly

#: How an example is driven: (ticks of tick_once, or None) and (a tick_while_running window).
_DRIVES = st.one_of(
    st.tuples(st.integers(1, 4), st.none()),
    st.tuples(st.just(0), st.sampled_from([0.0, 0.002, 0.01])),
)


async def check_document(xml: str, drive: tuple[int, float | None]) -> None:
    try:
        tree = aiobt.BehaviorTreeFactory().create_tree_from_text(xml)
    except Exception as error:
        assert_aiobt_error(error)
        event(f"load: {type(error).__name__}")
        return
    ticks, window = drive
    try:
        status = await run_briefly(tree, ticks, window)
    except Exception as error:
        assert_aiobt_error(error)
        event(f"run: {type(error).__name__}")
    else:
        event(f"run: {status.name if status is not None else 'cancelled'}")


@fuzz_default
@given(tree_documents(), _DRIVES)
async def test_valid_documents(xml: str, drive: tuple[int, float | None]) -> None:
    await check_document(xml, drive)


@fuzz_default
@given(corrupted_documents(), _DRIVES)
async def test_corrupted_documents(xml: str, drive: tuple[int, float | None]) -> None:
    await check_document(xml, drive)


@pytest.mark.slow
@pytest.mark.timeout(SLOW_TIMEOUT)
@fuzz_slow
@given(tree_documents(), _DRIVES)
async def test_valid_documents_slow(xml: str, drive: tuple[int, float | None]) -> None:
    await check_document(xml, drive)


@pytest.mark.slow
@pytest.mark.timeout(SLOW_TIMEOUT)
@fuzz_slow
@given(corrupted_documents(), _DRIVES)
async def test_corrupted_documents_slow(xml: str, drive: tuple[int, float | None]) -> None:
    await check_document(xml, drive)
