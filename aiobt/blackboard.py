"""Blackboard and Entry: scoped key/value storage with type locks (BT.CPP src/blackboard.cpp).

A ``Blackboard`` maps keys to ``Entry`` objects. SubTrees get a child blackboard whose parent is
the blackboard of the tree that contains them; a child sees its parent's entries only through
remapping (``add_subtree_remapping``) or autoremap, and ``@key`` always means the root.

Python types stand for C++ types: ``int`` is int64, ``float`` is double, ``str``, ``bool``,
``IntEnum`` subclasses, and ``None`` for a generic entry (BT.CPP's ``AnyTypeAllowed``).
"""

from __future__ import annotations

__all__ = ("EMPTY", "Blackboard", "Entry", "copy_into", "is_strongly_typed", "type_name")

# EMPTY and copy_into live in aiobt._empty and aiobt.convert; they are part of this
# module's API too.

import asyncio
import sys
import threading
import weakref
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Final

from aiobt._empty import EMPTY
from aiobt.convert import (
    INT64_MAX,
    INT64_MIN,
    check_int64,
    converter_for,
    copy_into,
    is_casting_safe,
)
from aiobt.errors import BlackboardError, TreeStateError

#: A watcher list is pruned of dead watchers when it reaches this size, then when it doubles.
_PRUNE_AT: Final = 16
_NO_DEFAULT: Final[Any] = object()
_get_ident = threading.get_ident


class Entry:
    """One blackboard entry.

    Attributes:
        value: the current value, or :data:`EMPTY`.
        type: the declared type (``int``, ``float``, ``str``, ``list[int]``, a class...),
            or ``None`` for a generic entry that takes its type from its first write.
        converter: the string converter of the declared type, or ``None``.
        sequence_id: +1 on every write.
    """

    __slots__ = ("converter", "sequence_id", "type", "value")

    def __init__(
        self,
        value: object = EMPTY,
        type: object = None,
        converter: Callable[[str], object] | None = None,
    ) -> None:
        self.value: Any = value
        self.type: Any = type
        self.converter: Callable[[str], object] | None = converter
        self.sequence_id: int = 0

    def __repr__(self) -> str:
        return (
            f"Entry(value={self.value!r}, type={type_name(self.type)}, "
            f"sequence_id={self.sequence_id})"
        )


def is_strongly_typed(declared: object) -> bool:
    """True unless ``declared`` is generic (``None``, ``object`` or ``typing.Any``)."""
    return declared is not None and declared is not object and declared is not Any


def type_name(declared: object) -> str:
    """A short name for a declared type, used in messages (``int``, ``list[int]``, ``any``)."""
    if not is_strongly_typed(declared):
        return "any"
    if isinstance(declared, type) and not hasattr(declared, "__origin__"):
        return declared.__name__
    return str(declared)


def _check_int64(key: str, value: object) -> None:
    """Refuse an ``int`` outside int64 (bool and IntEnum members are ints too)."""
    if isinstance(value, int) and not INT64_MIN <= value <= INT64_MAX:
        try:
            check_int64(value)
        except ValueError as exc:
            raise BlackboardError(f"Blackboard::set({key}): {exc}", key) from None


class _Watcher:
    """A weakly held callback, and how to tell whether its object (a tree) runs now."""

    __slots__ = ("ref", "running")

    def __init__(
        self, ref: weakref.WeakMethod[Callable[[], None]], running: Callable[[Any], bool] | None
    ) -> None:
        self.ref = ref
        self.running = running


def _event_loop_runs_here() -> bool:
    """An asyncio loop or a trio run is active in the calling thread."""
    if asyncio.events._get_running_loop() is not None:
        return True
    trio = sys.modules.get("trio")
    return trio is not None and bool(trio.lowlevel.in_trio_run())


class Blackboard:
    """Entries by key, with an optional parent scope (BT.CPP ``Blackboard``).

    Lookup of a key (``get_entry``): ``@key`` goes to the root; a local entry wins; else a
    remapped key is looked up in the parent under its external name; else, with autoremap
    on, a non-private key (not starting with ``_``) is looked up in the parent.

    Use :meth:`create`. ``bb[key]`` is ``bb.get(key)``; ``bb.get(key, default)`` returns
    ``default`` instead of raising. ``key in bb`` says whether the entry *holds a value*
    (``bb.get(key)`` would succeed); an entry can also be *declared* and still empty (the
    loader declares the entry of every port ``{key}``, a script ``key := ...`` that failed):
    ``bb.get_entry(key) is not None`` says that. ``bb.snapshot()`` is a plain ``dict`` of the
    local values.

    Threads: a blackboard belongs to the event loop of the trees that use it. While such a
    tree is running (inside ``async with tree``, ``run()`` or ``tick_while_running()``),
    ``set``/``unset`` from a thread that runs no event loop raise ``TreeStateError``: the
    write would race with the tree's ticks and could not wake it. From a worker thread, hand
    the write to the loop: ``anyio.from_thread.run_sync(bb.set, key, value)``. Before and
    after the trees run, any thread may write.
    """

    __slots__ = (
        "__weakref__",
        "_autoremap",
        "_loop_thread",
        "_parent",
        "_prune_at",
        "_remapping",
        "_storage",
        "_watchers",
    )

    def __init__(self, parent: Blackboard | None = None) -> None:
        #: Local entries. Invariant: no key starts with '@' (the script compiler relies on a
        #: plain ``dict.get`` here being the complete local lookup).
        self._storage: dict[str, Entry] = {}
        self._parent = parent
        #: internal key -> key in the parent (SubTree port remapping).
        self._remapping: dict[str, str] = {}
        self._autoremap = False
        #: Called after ``set``/``unset``: the trees using this blackboard, which then tick
        #: again (a reactive condition may see the change). Weak: a tree that is gone is
        #: dropped, the blackboard does not keep it alive. Invariant: at most twice the live
        #: watchers plus _PRUNE_AT entries (dead ones are pruned as watchers are added).
        self._watchers: list[_Watcher] = []
        self._prune_at = _PRUNE_AT
        #: The last thread seen writing with an event loop running in it: writes from it
        #: skip the thread check (a cache; 0 = none yet).
        self._loop_thread = 0

    @classmethod
    def create(cls, parent: Blackboard | None = None) -> Blackboard:
        """A new blackboard, child of ``parent`` when given."""
        return cls(parent)

    # -- scopes ---------------------------------------------------------------------------

    @property
    def parent(self) -> Blackboard | None:
        """The parent blackboard, or None for a root."""
        return self._parent

    def root(self) -> Blackboard:
        """The topmost ancestor (self for a root): where ``@key`` entries live."""
        bb = self
        while bb._parent is not None:
            bb = bb._parent
        return bb

    def add_subtree_remapping(self, internal: str, external: str) -> None:
        """Make ``internal`` here refer to ``external`` in the parent (first mapping wins)."""
        self._remapping.setdefault(internal, external)

    def enable_autoremap(self, flag: bool = True) -> None:
        """Let unresolved non-private keys fall through to the parent (``_autoremap``)."""
        self._autoremap = flag

    @property
    def autoremap(self) -> bool:
        """Whether autoremap is on."""
        return self._autoremap

    @property
    def remapping(self) -> dict[str, str]:
        """A copy of the internal -> external key remapping."""
        return dict(self._remapping)

    # -- entries --------------------------------------------------------------------------

    def get_entry(self, key: str) -> Entry | None:
        """The entry of ``key`` following the lookup rules, or None when there is none."""
        entry = self._storage.get(key)
        if entry is not None:
            return entry
        return self._find(key)

    def _find(self, key: str) -> Entry | None:
        # Iterative: a deep chain of SubTree scopes must not recurse.
        bb = self
        while True:
            if key[:1] == "@":
                bb = bb.root()
                key = key[1:]
            entry = bb._storage.get(key)
            if entry is not None:
                return entry
            parent = bb._parent
            if parent is None:
                return None
            external = bb._remapping.get(key)
            if external is not None:
                key = external
            elif not (bb._autoremap and key[:1] != "_"):
                return None
            bb = parent

    def create_entry(
        self,
        key: str,
        type: object = None,
        converter: Callable[[str], object] | None = None,
    ) -> Entry:
        """The entry of ``key``, created empty where the scoping rules put it (spec §4.3).

        ``@key`` is created in the root. An existing local entry is returned as it is (its
        type is not upgraded); a remapped key, or any non-private key under autoremap, is
        created in the parent. ``converter`` defaults to ``converter_for(type)``.

        Raises:
            BlackboardError: the entry exists with a different strong type; '@' appears
                twice; the key is remapped but there is no parent.
        """
        if converter is None and type is not None:
            converter = converter_for(type)
        bb = self
        if key[:1] == "@":
            if "@" in key[1:]:
                raise BlackboardError("Character '@' used multiple times in the key", key)
            bb = self.root()
            key = key[1:]
        while True:
            entry = bb._storage.get(key)
            if entry is not None:
                if is_strongly_typed(entry.type) and is_strongly_typed(type) and entry.type != type:
                    raise BlackboardError(
                        f"Blackboard entry [{key}]: once declared, the type of a port shall "
                        f"not change. Previously declared type [{type_name(entry.type)}], "
                        f"current type [{type_name(type)}]",
                        key,
                    )
                return entry
            external = bb._remapping.get(key)
            if external is None and not (bb._autoremap and key[:1] != "_"):
                entry = Entry(EMPTY, type, converter)
                bb._storage[key] = entry
                return entry
            if bb._parent is None:
                raise BlackboardError("Missing parent blackboard", key)
            if external is not None:
                key = external
            bb = bb._parent

    def create_local_entry(self, key: str, value: object) -> Entry:
        """Store ``value`` under ``key`` in this blackboard, ignoring remapping and autoremap.

        Used for SubTree literal ports. A new entry is typed by the value (generic for a
        ``str``, as :meth:`set` does); an existing local entry is written with :meth:`set`'s
        rules.
        """
        if key[:1] == "@":
            raise BlackboardError(f"A local entry can not use the root prefix: [{key}]", key)
        entry = self._storage.get(key)
        if entry is None:
            _check_int64(key, value)
            declared = None if isinstance(value, str) else type(value)
            entry = Entry(value, declared, converter_for(declared))
            entry.sequence_id = 1
            self._storage[key] = entry
        else:
            self._write(key, entry, value)
        return entry

    # -- values ---------------------------------------------------------------------------

    def add_watcher(
        self, callback: Callable[[], None], running: Callable[[Any], bool] | None = None
    ) -> None:
        """Call the bound method ``callback`` after every ``set``/``unset`` on this
        blackboard. It is held weakly: once its object is gone the watcher is dropped.

        Args:
            callback: a bound method (``obj.method``).
            running: ``running(obj)`` says whether ``obj`` (a tree's state) is running now;
                while one is, writes from a thread without an event loop are refused.
        """
        self._add(_Watcher(weakref.WeakMethod(callback), running))

    @staticmethod
    def watch_all(
        blackboards: Iterable[Blackboard],
        callback: Callable[[], None],
        running: Callable[[Any], bool] | None = None,
    ) -> None:
        """``add_watcher(callback, running)`` on each of ``blackboards`` (the scopes of one
        tree), with one weak reference for all of them."""
        watcher = _Watcher(weakref.WeakMethod(callback), running)
        for blackboard in blackboards:
            blackboard._add(watcher)

    def _add(self, watcher: _Watcher) -> None:
        watchers = self._watchers
        if len(watchers) >= self._prune_at:
            watchers[:] = [w for w in watchers if w.ref() is not None]
            self._prune_at = max(_PRUNE_AT, 2 * len(watchers))
        watchers.append(watcher)

    @property
    def watcher_count(self) -> int:
        """How many watchers are registered (dead ones not pruned yet included)."""
        return len(self._watchers)

    def _notify(self) -> None:
        watchers = self._watchers
        dead = False
        for watcher in watchers:
            callback = watcher.ref()
            if callback is None:
                dead = True
            else:
                callback()
        if dead:
            watchers[:] = [w for w in watchers if w.ref() is not None]

    def _check_thread(self, operation: str, key: str) -> None:
        """Before a write by a thread not known to run an event loop: refuse it while a
        tree using this blackboard is running."""
        if _event_loop_runs_here():
            self._loop_thread = _get_ident()
            return
        for watcher in self._watchers:
            running = watcher.running
            owner = getattr(watcher.ref(), "__self__", None)
            if running is not None and owner is not None and running(owner):
                raise TreeStateError(
                    f"Blackboard.{operation}('{key}') was called from a thread that runs no "
                    "event loop while a tree using this blackboard is running: the write "
                    "would race with the tree's ticks and could not wake it. Write from the "
                    f"event loop's thread, e.g. anyio.from_thread.run_sync(bb.{operation}, "
                    "...) in a thread started by anyio.to_thread.run_sync"
                )

    def set(self, key: str, value: object) -> None:
        """Write ``value`` to ``key`` with BT.CPP's type-lock rules (spec §4.4).

        A missing entry is created, typed by the value (generic for a ``str``). A generic
        entry takes the value's type. A typed entry accepts its own type, a string its
        converter can parse, or a number that fits exactly; numbers are stored in the
        entry's kind (2.0 into an int entry stores 2). An ``int`` stands for int64 here as
        everywhere in aiobt: one outside the int64 range is refused, on the first write as on
        any other.

        Raises:
            BlackboardError: the value breaks the entry's type lock, or is an ``int`` outside
                the int64 range.
        """
        if self._watchers and _get_ident() != self._loop_thread:
            self._check_thread("set", key)
        entry = self._storage.get(key)
        if entry is not None:
            declared = entry.type
            # Fast path, the declared type itself: every rule below ends in a plain store.
            if declared is type(value) and (
                declared is not int or INT64_MIN <= value <= INT64_MAX  # type: ignore[operator]
            ):
                entry.value = value
                entry.sequence_id += 1
                if self._watchers:
                    self._notify()
                return
        elif key[:1] == "@":
            self.root().set(key[1:], value)
            return
        else:
            entry = self._find(key)
        if entry is None:
            _check_int64(key, value)
            declared = None if isinstance(value, str) else type(value)
            entry = self.create_entry(key, declared)
            entry.value = value
            entry.sequence_id += 1
        else:
            self._write(key, entry, value)
        if self._watchers:
            self._notify()

    def _write(self, key: str, entry: Entry, value: object) -> None:
        declared = entry.type
        if not is_strongly_typed(declared):
            _check_int64(key, value)
            entry.type = type(value)
            entry.converter = converter_for(entry.type)
            entry.value = value
            entry.sequence_id += 1
            return
        new_type = type(value)
        if new_type is not declared and new_type is not type(entry.value):
            if isinstance(value, str) and entry.converter is not None:
                try:
                    value = entry.converter(value)
                except ValueError as exc:
                    raise BlackboardError(f"Blackboard::set({key}): {exc}", key) from None
            elif not is_casting_safe(value, declared):
                raise BlackboardError(
                    f"Blackboard::set({key}): once declared, the type of a port shall not "
                    f"change. Previously declared type [{type_name(declared)}], current type "
                    f"[{type_name(new_type)}]",
                    key,
                )
        try:
            entry.value = copy_into(value, entry.value)
        except ValueError as exc:
            raise BlackboardError(f"Blackboard::set({key}): {exc}", key) from None
        entry.sequence_id += 1

    def get(self, key: str, default: Any = _NO_DEFAULT) -> Any:
        """The value of ``key`` (following the lookup rules), or ``default`` when given and
        the entry is missing or empty (like ``dict.get``, but without a default it raises).

        Raises:
            BlackboardError: (a ``KeyError``) no default, and there is no such entry or it is
                empty.
        """
        # get_entry inline: a local hit costs one dict lookup, not a call more.
        entry = self._storage.get(key)
        if entry is None:
            entry = self._find(key)
            if entry is None:
                if default is not _NO_DEFAULT:
                    return default
                raise BlackboardError(f"Blackboard.get() error. Missing key [{key}]", key)
        value = entry.value
        if value is EMPTY:
            if default is not _NO_DEFAULT:
                return default
            raise BlackboardError(
                f"Blackboard.get() error. Entry [{key}] hasn't been initialized, yet", key
            )
        return value

    def snapshot(self) -> dict[str, Any]:
        """The local entries that hold a value, as a new plain ``dict`` (key -> value).

        Entries of a parent reached through remapping or autoremap are not included (they
        are the parent's: ``bb.parent.snapshot()``), nor declared entries that are empty.
        The values are not copied: a mutable value is the same object.
        """
        return {key: e.value for key, e in self._storage.items() if e.value is not EMPTY}

    def unset(self, key: str) -> None:
        """Remove the local entry ``key`` (no remapping, no ``@``); a missing key is a no-op."""
        watchers = self._watchers
        if watchers and _get_ident() != self._loop_thread:
            self._check_thread("unset", key)
        if self._storage.pop(key, None) is not None and watchers:
            self._notify()

    def get_keys(self) -> list[str]:
        """The local keys."""
        return list(self._storage)

    def __getitem__(self, key: str) -> Any:
        return self.get(key)

    def __setitem__(self, key: str, value: object) -> None:
        self.set(key, value)

    def __contains__(self, key: object) -> bool:
        """``key`` has an entry that holds a value (not just declared: see the class)."""
        if not isinstance(key, str):
            return False
        entry = self.get_entry(key)
        return entry is not None and entry.value is not EMPTY

    def __iter__(self) -> Iterator[str]:
        return iter(list(self._storage))

    def __repr__(self) -> str:
        return f"<Blackboard keys={self.get_keys()!r}{' (child)' if self._parent else ''}>"
