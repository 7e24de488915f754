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

import weakref
from collections.abc import Callable, Iterator
from typing import Any

from aiobt._empty import EMPTY
from aiobt.convert import (
    INT64_MAX,
    INT64_MIN,
    check_int64,
    converter_for,
    copy_into,
    is_casting_safe,
)
from aiobt.errors import BlackboardError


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


class Blackboard:
    """Entries by key, with an optional parent scope (BT.CPP ``Blackboard``).

    Lookup of a key (``get_entry``): ``@key`` goes to the root; a local entry wins; else a
    remapped key is looked up in the parent under its external name; else, with autoremap
    on, a non-private key (not starting with ``_``) is looked up in the parent.

    Use :meth:`create`; ``bb[key]`` is ``bb.get(key)``, ``key in bb`` is
    ``bb.get_entry(key) is not None``.
    """

    __slots__ = ("__weakref__", "_autoremap", "_parent", "_remapping", "_storage", "_watchers")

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
        #: dropped, the blackboard does not keep it alive.
        self._watchers: list[weakref.WeakMethod[Callable[[], None]]] = []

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

    def add_watcher(self, callback: Callable[[], None]) -> None:
        """Call the bound method ``callback`` after every ``set``/``unset`` on this
        blackboard (held weakly)."""
        self._watchers.append(weakref.WeakMethod(callback))

    def _notify(self) -> None:
        alive = False
        for ref in self._watchers:
            callback = ref()
            if callback is None:
                continue
            alive = True
            callback()
        if not alive:
            self._watchers.clear()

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

    def get(self, key: str) -> Any:
        """The value of ``key``.

        Raises:
            BlackboardError: (a ``KeyError``) there is no such entry, or it is empty.
        """
        entry = self.get_entry(key)
        if entry is None:
            raise BlackboardError(f"Blackboard.get() error. Missing key [{key}]", key)
        value = entry.value
        if value is EMPTY:
            raise BlackboardError(
                f"Blackboard.get() error. Entry [{key}] hasn't been initialized, yet", key
            )
        return value

    def unset(self, key: str) -> None:
        """Remove the local entry ``key`` (no remapping, no ``@``); a missing key is a no-op."""
        if self._storage.pop(key, None) is not None and self._watchers:
            self._notify()

    def get_keys(self) -> list[str]:
        """The local keys."""
        return list(self._storage)

    def __getitem__(self, key: str) -> Any:
        return self.get(key)

    def __setitem__(self, key: str, value: object) -> None:
        self.set(key, value)

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and self.get_entry(key) is not None

    def __iter__(self) -> Iterator[str]:
        return iter(list(self._storage))

    def __repr__(self) -> str:
        return f"<Blackboard keys={self.get_keys()!r}{' (child)' if self._parent else ''}>"
