"""The ``<aiobt script #N>`` names of compiled scripts stay bounded (issue 12).

CPython keeps every distinct filename given to ``compile()`` alive, and ``linecache`` keeps
the source of each; a service compiling ever new script texts (code read from the
blackboard) grew by about 70 bytes a script before. Names are now reused once the code
compiled under them is gone, so what is kept follows the compile cache (an LRU of 1,024).
"""

from __future__ import annotations

import gc
import linecache
import traceback
from typing import Any

import pytest

from aiobt import Blackboard, ScriptError
from aiobt.script import _compiled, parse_script
from aiobt.script import compiler as script_compiler

CACHE_SIZE = 1024


def _aiobt_lines() -> int:
    return sum(1 for name in linecache.cache if name.startswith("<aiobt script #"))


def test_names_and_source_lines_follow_the_compile_cache() -> None:
    gc.collect()
    made_before = script_compiler._names.made
    for number in range(CACHE_SIZE + 600):
        parse_script(f"x := {number} + 0.5 * y")  # every text distinct
    gc.collect()
    assert script_compiler._names.made - made_before <= CACHE_SIZE + 1
    assert _aiobt_lines() <= CACHE_SIZE + 64  # the cache, and a few scripts other tests hold


def test_evicted_script_releases_its_name_without_the_cyclic_gc() -> None:
    _compiled.cache_clear()
    script: Any = parse_script("q := 41 + 1")
    name = script.__code__.co_filename
    assert linecache.getline(name, 1) == "q := 41 + 1"
    gc.disable()
    try:
        del script
        _compiled.cache_clear()
        assert name not in linecache.cache  # freed by reference counting alone
    finally:
        gc.enable()
    reused: Any = parse_script("q := 43")
    assert reused.__code__.co_filename == name
    assert linecache.getline(name, 1) == "q := 43"


def test_a_traceback_keeps_the_name_and_lines_of_its_script() -> None:
    _compiled.cache_clear()
    script: Any = parse_script("a := 1\nb := a - 'x'")
    name = script.__code__.co_filename
    with pytest.raises(ScriptError) as info:
        script(Blackboard.create())
    error = info.value
    del script, info
    _compiled.cache_clear()
    gc.collect()
    other: Any = parse_script("c := 2")
    assert other.__code__.co_filename != name  # still in use
    frames = [f for f in traceback.extract_tb(error.__traceback__) if f.filename == name]
    assert frames[-1].lineno == 2
    assert linecache.getline(name, 2).strip() == "b := a - 'x'"
