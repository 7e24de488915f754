"""The backends of the timing tests: asyncio in real time, trio on a mock clock.

On trio's ``MockClock(autojump_threshold=0)`` virtual time jumps to the next deadline as soon
as every task is blocked, so durations are exact and the tests are fast. On asyncio only
orderings and lower bounds are checked, never upper bounds of real time.
"""

from __future__ import annotations

__all__ = ("EARLY", "anyio_backend", "check_duration", "virtual_time")

from typing import Any

import pytest
import trio.testing

#: asyncio's loop runs a timer when it is due within its clock resolution (1 ms here).
EARLY = 0.002


@pytest.fixture(
    params=[
        pytest.param(("asyncio", {"debug": True}), id="asyncio"),
        pytest.param("trio-mock", id="trio-mock"),
    ]
)
def anyio_backend(request: pytest.FixtureRequest) -> Any:
    if request.param == "trio-mock":
        return ("trio", {"clock": trio.testing.MockClock(autojump_threshold=0)})
    return request.param


@pytest.fixture
def virtual_time(anyio_backend: Any) -> bool:
    """True when the test runs on the mock clock, where durations are exact."""
    return bool(anyio_backend[0] == "trio")


def check_duration(elapsed: float, expected: float, virtual_time: bool) -> None:
    """At least ``expected`` (minus the clock's resolution); exactly it on the mock clock."""
    assert elapsed >= expected - EARLY
    if virtual_time:
        assert elapsed == pytest.approx(expected, abs=1e-6)
