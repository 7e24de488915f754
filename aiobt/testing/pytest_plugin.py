"""aiobt's pytest plugin: fixtures for testing trees (loaded through the ``pytest11`` entry
point ``aiobt`` as soon as aiobt is installed; ``-p no:aiobt`` turns it off).

Fixtures:

* ``bt_factory``: a fresh ``BehaviorTreeFactory``.
* ``virtual_clock``: the ``VirtualClock`` the test's event loop runs on. It needs an
  ``anyio_backend`` on virtual time; put this in your ``conftest.py``::

      from aiobt.testing.pytest_plugin import virtual_anyio_backend

      anyio_backend = virtual_anyio_backend()          # asyncio and trio, virtual time

  Every async test of that folder then runs on both backends, with a fresh clock each.
* ``bt_recorder``: ``bt_recorder(tree)`` gives a ``TransitionRecorder``, closed after the
  test.

Works with anyio's pytest plugin (``anyio_mode = "auto"`` or ``@pytest.mark.anyio``). With
pytest-asyncio, pass the clock's loop instead: ``VirtualClock().new_event_loop`` is a loop
factory.
"""

from __future__ import annotations

__all__ = ("bt_factory", "bt_recorder", "virtual_anyio_backend", "virtual_clock")

from collections.abc import Callable, Iterator, Mapping
from typing import Any

import pytest

from ..factory import BehaviorTreeFactory
from ..tree import Tree
from .clock import _TRIO_CLOCKS, BACKENDS, VirtualClock
from .trace import TransitionRecorder

BackendSpec = str | tuple[str, Mapping[str, Any]]

_RECIPE = (
    "the virtual_clock fixture needs an anyio_backend on virtual time; add to your "
    "conftest.py:\n\n"
    "    from aiobt.testing.pytest_plugin import virtual_anyio_backend\n\n"
    "    anyio_backend = virtual_anyio_backend()\n"
)


def virtual_anyio_backend(*backends: BackendSpec, autojump_threshold: float = 0.0) -> Any:
    """An ``anyio_backend`` fixture running each test on virtual time, with a fresh clock.

    Assign it to the name ``anyio_backend`` in a ``conftest.py`` or a test module.

    Args:
        *backends: ``"asyncio"``, ``"trio"``, or ``(name, options)`` pairs such as
            ``("asyncio", {"debug": True})``; default: both backends.
        autojump_threshold: see ``VirtualClock``.

    Returns:
        The fixture function (parametrized over the backends, ids ``asyncio``/``trio``).

    Raises:
        ValueError: an unknown backend.
    """
    specs: list[tuple[str, dict[str, Any]]] = []
    for spec in backends or BACKENDS:
        name, options = (spec, {}) if isinstance(spec, str) else (spec[0], dict(spec[1]))
        if name not in BACKENDS:
            raise ValueError(f"virtual time supports the backends {BACKENDS} (got {name!r})")
        specs.append((name, options))

    @pytest.fixture(
        name="anyio_backend",
        params=[pytest.param(spec, id=spec[0]) for spec in specs],
    )
    def anyio_backend(request: pytest.FixtureRequest) -> tuple[str, dict[str, Any]]:
        name, options = request.param
        clock = VirtualClock(autojump_threshold=autojump_threshold)
        return clock.anyio_backend(name, options)

    return anyio_backend


def _clock_of(anyio_backend: object) -> VirtualClock | None:
    if not isinstance(anyio_backend, tuple) or len(anyio_backend) != 2:
        return None
    options = anyio_backend[1]
    if not isinstance(options, Mapping):
        return None
    factory = options.get("loop_factory")
    owner = getattr(factory, "__self__", None)
    if isinstance(owner, VirtualClock):
        return owner
    clock = options.get("clock")
    if clock is not None:
        return _TRIO_CLOCKS.get(clock)
    return None


@pytest.fixture
def bt_factory() -> BehaviorTreeFactory:
    """A fresh ``BehaviorTreeFactory`` (the built-in nodes only)."""
    return BehaviorTreeFactory()


@pytest.fixture
def virtual_clock(anyio_backend: object) -> VirtualClock:
    """The ``VirtualClock`` of this test's event loop.

    Raises:
        pytest.UsageError: ``anyio_backend`` is not on virtual time (the message gives the
            one-line fix).
    """
    clock = _clock_of(anyio_backend)
    if clock is None:
        raise pytest.UsageError(f"{_RECIPE}(anyio_backend is {anyio_backend!r})")
    return clock


@pytest.fixture
def bt_recorder() -> Iterator[Callable[[Tree], TransitionRecorder]]:
    """``bt_recorder(tree)``: a ``TransitionRecorder`` of ``tree``, closed after the test."""
    recorders: list[TransitionRecorder] = []

    def record(tree: Tree, **options: Any) -> TransitionRecorder:
        recorder = TransitionRecorder(tree, **options)
        recorders.append(recorder)
        return recorder

    yield record
    for recorder in recorders:
        recorder.close()
