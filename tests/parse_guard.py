"""Deterministic checks that hostile XML is refused before it is parsed (no clock involved).

A refusal in time is a refusal before lxml sees the document: the parser is never built and
never called, and the Python heap stays small. Both are counted, not timed.
"""

from __future__ import annotations

import contextlib
import tracemalloc
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from lxml import etree  # what aiobt.xml.reader parses with

#: Python heap growth a refused document may cause at its peak: the document, its ASCII view,
#: the error. An expanded billion laughs is gigabytes; 10,000 x ``&a;`` of 100 kB is 1 GB.
MAX_REFUSAL_PEAK = 2_000_000

_PARSER_ENTRY_POINTS = ("XMLParser", "fromstring")


@dataclass
class ParseGuard:
    """What the guarded block did: the lxml entry points it called, its heap peak (bytes)."""

    parser_calls: list[str] = field(default_factory=list)
    peak: int = 0


@contextlib.contextmanager
def refused_before_parsing(max_peak: int = MAX_REFUSAL_PEAK) -> Iterator[ParseGuard]:
    """The block must neither build nor call lxml's parser (``aiobt.xml.reader``'s), nor
    grow the Python heap by more than ``max_peak`` bytes at its peak: checked when it ends."""
    guard = ParseGuard()

    def refuse(name: str) -> Callable[..., Any]:
        def called(*args: object, **kwargs: object) -> Any:
            guard.parser_calls.append(name)
            raise AssertionError(f"etree.{name} called: the XML reached the parser")

        return called

    originals = {name: getattr(etree, name) for name in _PARSER_ENTRY_POINTS}
    was_tracing = tracemalloc.is_tracing()
    if not was_tracing:
        tracemalloc.start()
    tracemalloc.reset_peak()
    baseline, _ = tracemalloc.get_traced_memory()
    for name in _PARSER_ENTRY_POINTS:
        setattr(etree, name, refuse(name))
    try:
        yield guard
        guard.peak = tracemalloc.get_traced_memory()[1] - baseline
    finally:
        for name, original in originals.items():
            setattr(etree, name, original)
        if not was_tracing:
            tracemalloc.stop()
    assert guard.parser_calls == []
    assert guard.peak <= max_peak, f"{guard.peak} bytes at the peak (limit: {max_peak} bytes)"
