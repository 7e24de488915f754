"""Blackboard and Entry (BT.CPP blackboard.cpp; spec §4.1-4.4, §4.9)."""

from __future__ import annotations

import gc
from enum import IntEnum

import pytest

import aiobt
from aiobt.blackboard import EMPTY, Blackboard, Entry, copy_into, is_strongly_typed, type_name
from aiobt.errors import BlackboardError


class Color(IntEnum):
    RED = 1
    GREEN = 2


def test_blackboard_create_has_no_parent() -> None:
    bb = Blackboard.create()
    assert bb.parent is None
    assert bb.root() is bb
    assert bb.get_keys() == []


def test_set_then_get_returns_value() -> None:
    bb = Blackboard.create()
    bb.set("a", 5)
    assert bb.get("a") == 5
    assert bb["a"] == 5
    assert "a" in bb
    assert "b" not in bb
    assert 3 not in bb


def test_setitem_is_set() -> None:
    bb = Blackboard.create()
    bb["x"] = "text"
    assert bb.get("x") == "text"


def test_get_missing_key_raises_keyerror() -> None:
    bb = Blackboard.create()
    with pytest.raises(KeyError) as info:
        bb.get("nope")
    assert isinstance(info.value, BlackboardError)
    assert str(info.value) == "Blackboard.get() error. Missing key [nope]"
    assert info.value.key == "nope"
    with pytest.raises(BlackboardError, match=r"Missing key \[nope\]"):
        bb["nope"]


def test_get_empty_entry_raises_not_initialized() -> None:
    bb = Blackboard.create()
    bb.create_entry("e", int)
    assert "e" not in bb  # declared, but holds no value
    with pytest.raises(BlackboardError) as info:
        bb.get("e")
    assert str(info.value) == "Blackboard.get() error. Entry [e] hasn't been initialized, yet"
    assert "initialized" in str(info.value)


class TestErgonomics:
    """``get(key, default)``, ``in`` (holds a value) and ``snapshot()`` (issue 12)."""

    def test_get_with_a_default_returns_it_for_missing_and_empty_entries(self) -> None:
        bb = Blackboard.create()
        bb.create_entry("declared", int)
        bb.set("zero", 0)
        assert bb.get("missing", 7) == 7
        assert bb.get("declared", None) is None
        assert bb.get("zero", 7) == 0  # a falsy value is a value
        with pytest.raises(BlackboardError, match=r"Missing key \[missing\]"):
            bb.get("missing")

    def test_get_with_a_default_follows_the_lookup_rules(self) -> None:
        parent = Blackboard.create()
        parent.set("outer", 1)
        child = Blackboard.create(parent)
        child.add_subtree_remapping("inner", "outer")
        assert child.get("inner", 0) == 1
        assert child.get("outer", 0) == 0  # not remapped, no autoremap
        assert child.get("@outer", 0) == 1

    def test_in_says_whether_the_entry_holds_a_value(self) -> None:
        bb = Blackboard.create()
        bb.create_entry("declared")
        bb.set("none", None)
        assert "declared" not in bb
        assert bb.get_entry("declared") is not None  # declared
        assert "none" in bb  # None is a value
        assert "missing" not in bb
        assert bb.get_entry("missing") is None
        assert 3 not in bb

    def test_snapshot_is_a_plain_dict_of_the_local_values(self) -> None:
        parent = Blackboard.create()
        parent.set("outer", 1)
        bb = Blackboard.create(parent)
        bb.enable_autoremap()
        bb.create_local_entry("x", 2)
        bb.create_entry("_empty_local", int)
        bb.set("_s", "text")
        snapshot = bb.snapshot()
        assert snapshot == {"x": 2, "_s": "text"}
        assert type(snapshot) is dict
        snapshot["x"] = 99
        assert bb.get("x") == 2  # a copy of the mapping
        assert parent.snapshot() == {"outer": 1}


class TestWatchers:
    """A blackboard shared by many trees keeps a bounded list of watchers (issue 12)."""

    class _Tree:
        def on_write(self) -> None:
            self.writes = getattr(self, "writes", 0) + 1

    def test_dead_watchers_are_pruned_as_new_ones_are_added(self) -> None:
        bb = Blackboard.create()
        keep = [self._Tree() for _ in range(3)]
        for owner in keep:
            bb.add_watcher(owner.on_write)
        for _ in range(50_000):
            bb.add_watcher(self._Tree().on_write)  # dead as soon as added
            assert bb.watcher_count <= 2 * len(keep) + 16
        bb.set("k", 1)
        assert [owner.writes for owner in keep] == [1, 1, 1]

    def test_live_watchers_are_kept(self) -> None:
        bb = Blackboard.create()
        owners = [self._Tree() for _ in range(100)]
        for owner in owners:
            bb.add_watcher(owner.on_write)
        assert bb.watcher_count == 100
        bb.set("k", 1)
        assert all(owner.writes == 1 for owner in owners)

    def test_trees_sharing_a_blackboard_leave_a_bounded_watcher_list(self) -> None:
        shared = Blackboard.create()
        factory = aiobt.BehaviorTreeFactory()
        factory.register_behavior_tree_from_text(
            '<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>'
        )
        for count in range(1, 3_001):
            factory.create_tree("M", Blackboard.create(shared))
            if count % 100 == 0:
                gc.collect()  # trees hold reference cycles: at most 100 are alive here
            assert shared.watcher_count <= 2 * 100 + 16


def test_get_keys_lists_local_keys_only() -> None:
    parent = Blackboard.create()
    parent.set("p", 1)
    child = Blackboard.create(parent)
    child.enable_autoremap()
    child.set("_local", 2)
    assert child.get_keys() == ["_local"]
    assert sorted(parent.get_keys()) == ["p"]
    assert list(child) == ["_local"]


def test_unset_removes_local_key_and_ignores_missing() -> None:
    parent = Blackboard.create()
    parent.set("a", 1)
    child = Blackboard.create(parent)
    child.add_subtree_remapping("a", "a")
    child.unset("a")  # not local: no-op, no remapping
    assert parent.get("a") == 1
    parent.unset("a")
    assert "a" not in parent
    parent.unset("a")  # missing: no-op


def test_entry_has_slots_and_counts_writes() -> None:
    bb = Blackboard.create()
    bb.set("n", 1)
    entry = bb.get_entry("n")
    assert isinstance(entry, Entry)
    assert not hasattr(entry, "__dict__")
    assert entry.sequence_id == 1
    bb.set("n", 2)
    bb.set("n", 3)
    assert entry.sequence_id == 3
    assert "sequence_id=3" in repr(entry)


def test_empty_is_a_falsy_singleton() -> None:
    assert repr(EMPTY) == "EMPTY"
    assert not EMPTY
    assert type(EMPTY)() is EMPTY


class TestLookup:
    def test_at_key_reads_the_root(self) -> None:
        root = Blackboard.create()
        root.set("g", 1)
        child = Blackboard.create(Blackboard.create(root))
        assert child.root() is root
        assert child.get("@g") == 1
        assert child.get_entry("g") is None
        assert root.get("@g") == 1

    def test_remapped_key_reads_the_parent_under_its_external_name(self) -> None:
        parent = Blackboard.create()
        parent.set("outer", 7)
        child = Blackboard.create(parent)
        child.add_subtree_remapping("inner", "outer")
        assert child.get("inner") == 7
        assert child.get_entry("outer") is None

    def test_first_remapping_wins(self) -> None:
        parent = Blackboard.create()
        parent.set("one", 1)
        parent.set("two", 2)
        child = Blackboard.create(parent)
        child.add_subtree_remapping("k", "one")
        child.add_subtree_remapping("k", "two")
        assert child.get("k") == 1
        assert child.remapping == {"k": "one"}

    def test_autoremap_reads_non_private_keys_from_the_parent(self) -> None:
        parent = Blackboard.create()
        parent.set("a", 1)
        parent.set("_p", 2)
        child = Blackboard.create(parent)
        assert child.get_entry("a") is None
        child.enable_autoremap()
        assert child.autoremap
        assert child.get("a") == 1
        assert child.get_entry("_p") is None

    def test_local_entry_shadows_the_parent(self) -> None:
        parent = Blackboard.create()
        parent.set("a", 1)
        child = Blackboard.create(parent)
        child.enable_autoremap()
        child.create_local_entry("a", 2)
        assert child.get("a") == 2
        assert parent.get("a") == 1

    def test_remapping_chains_through_several_scopes(self) -> None:
        top = Blackboard.create()
        top.set("x", "top")
        middle = Blackboard.create(top)
        middle.add_subtree_remapping("m", "x")
        bottom = Blackboard.create(middle)
        bottom.enable_autoremap()
        bottom.add_subtree_remapping("b", "m")
        assert bottom.get("b") == "top"
        assert bottom.get_entry("m") is middle.get_entry("m") is top.get_entry("x")

    def test_deep_scope_chain_does_not_recurse(self) -> None:
        bb = Blackboard.create()
        bb.set("deep", 1)
        for _ in range(5000):
            bb = Blackboard.create(bb)
            bb.enable_autoremap()
        assert bb.get("deep") == 1
        bb.set("new", 2)
        assert bb.root().get("new") == 2


class TestCreateEntry:
    def test_create_entry_is_empty_and_typed(self) -> None:
        bb = Blackboard.create()
        entry = bb.create_entry("n", int)
        assert entry.value is EMPTY
        assert entry.type is int
        assert entry.converter is not None
        assert entry.converter("12") == 12

    def test_create_entry_returns_existing_entry(self) -> None:
        bb = Blackboard.create()
        first = bb.create_entry("n", int)
        assert bb.create_entry("n", int) is first
        assert bb.create_entry("n") is first  # generic next to typed: fine
        generic = bb.create_entry("g")
        assert bb.create_entry("g", float) is generic
        assert generic.type is None  # the type is not upgraded

    def test_create_entry_with_another_strong_type_fails(self) -> None:
        bb = Blackboard.create()
        bb.create_entry("n", int)
        with pytest.raises(BlackboardError) as info:
            bb.create_entry("n", float)
        assert str(info.value) == (
            "Blackboard entry [n]: once declared, the type of a port shall not change. "
            "Previously declared type [int], current type [float]"
        )

    def test_create_at_key_goes_to_the_root(self) -> None:
        root = Blackboard.create()
        child = Blackboard.create(root)
        entry = child.create_entry("@r", str)
        assert root.get_entry("r") is entry
        assert child.get_keys() == []

    def test_create_with_two_at_signs_fails(self) -> None:
        with pytest.raises(BlackboardError, match=r"Character '@' used multiple times in the key"):
            Blackboard.create().create_entry("@a@b")

    def test_create_remapped_key_goes_to_the_parent(self) -> None:
        parent = Blackboard.create()
        child = Blackboard.create(parent)
        child.add_subtree_remapping("inner", "outer")
        entry = child.create_entry("inner", int)
        assert parent.get_entry("outer") is entry
        assert child.get_keys() == []

    def test_create_under_autoremap_goes_to_the_parent_unless_private(self) -> None:
        parent = Blackboard.create()
        child = Blackboard.create(parent)
        child.enable_autoremap()
        child.create_entry("shared")
        child.create_entry("_mine")
        assert parent.get_keys() == ["shared"]
        assert child.get_keys() == ["_mine"]

    def test_create_remapped_key_without_parent_fails(self) -> None:
        bb = Blackboard.create()
        bb.add_subtree_remapping("a", "b")
        with pytest.raises(BlackboardError, match=r"Missing parent blackboard"):
            bb.create_entry("a")

    def test_create_local_entry_ignores_autoremap(self) -> None:
        parent = Blackboard.create()
        child = Blackboard.create(parent)
        child.enable_autoremap()
        entry = child.create_local_entry("x", 41)
        assert child.get_keys() == ["x"]
        assert parent.get_keys() == []
        assert (entry.value, entry.type) == (41, int)
        text = child.create_local_entry("s", "true")
        assert text.type is None  # strings are generic, like set()

    def test_create_local_entry_rejects_root_prefix(self) -> None:
        with pytest.raises(BlackboardError, match=r"root prefix"):
            Blackboard.create().create_local_entry("@x", 1)


class TestSetTypeLock:
    """set() with BT.CPP's rules (spec §4.4)."""

    def test_new_string_entry_is_generic(self) -> None:
        bb = Blackboard.create()
        bb.set("s", "abc")
        entry = bb.get_entry("s")
        assert entry is not None
        assert entry.type is None
        bb.set("s", 5)  # a generic entry takes the new value's type
        assert bb.get("s") == 5
        assert entry.converter is not None  # now typed int, with int's converter
        assert entry.converter("7") == 7

    def test_new_number_entry_is_typed(self) -> None:
        bb = Blackboard.create()
        bb.set("n", 5)
        entry = bb.get_entry("n")
        assert entry is not None
        assert entry.type is int

    def test_generic_entry_becomes_typed_even_by_a_string(self) -> None:
        bb = Blackboard.create()
        bb.create_entry("c")
        bb.set("c", "1")
        entry = bb.get_entry("c")
        assert entry is not None
        assert entry.type is str

    @pytest.mark.parametrize(
        ("declared", "first", "value", "stored"),
        [
            (int, 5, "12", 12),  # the declared type's converter parses strings
            (int, 5, 2.0, 2),  # an integral double fits an int
            (int, 5, True, 1),
            (float, 1.5, 3, 3.0),
            (str, "a", "b", "b"),
            (bool, True, False, False),
            (float, 1.5, "2.5", 2.5),
            (Color, Color.RED, "GREEN", Color.GREEN),
            (Color, Color.RED, Color.GREEN, Color.GREEN),
        ],
    )
    def test_typed_entry_accepts_compatible_value(
        self, declared: type, first: object, value: object, stored: object
    ) -> None:
        bb = Blackboard.create()
        bb.create_entry("k", declared)
        bb.set("k", first)
        bb.set("k", value)
        assert bb.get("k") == stored
        assert type(bb.get("k")) is type(stored)

    @pytest.mark.parametrize(
        ("declared", "first", "value", "message"),
        [
            (int, 5, 2.5, r"Previously declared type \[int\], current type \[float\]"),
            (int, 5, "abc", r"Can't convert string \[abc\] to integer"),
            (int, 5, [1], r"current type \[list\]"),
            (str, "a", 5, r"Previously declared type \[str\], current type \[int\]"),
            (bool, True, 1, r"Previously declared type \[bool\], current type \[int\]"),
            (float, 1.5, 2**53 + 1, r"current type \[int\]"),
            (float, 1.5, 2**60, r"Loss of precision"),  # a safe cast, but copyInto checks
            (int, 5, 2**63, r"Value outside the int64 range"),
        ],
    )
    def test_typed_entry_rejects_other_types(
        self, declared: type, first: object, value: object, message: str
    ) -> None:
        bb = Blackboard.create()
        bb.create_entry("k", declared)
        bb.set("k", first)
        with pytest.raises(BlackboardError, match=message) as info:
            bb.set("k", value)
        assert str(info.value).startswith("Blackboard::set(k): ")
        assert bb.get("k") == first

    def test_empty_typed_entry_takes_a_safe_number_as_is(self) -> None:
        bb = Blackboard.create()
        bb.create_entry("k", int)
        bb.set("k", 2.0)  # BT.CPP: copyInto an empty value keeps the source
        assert bb.get("k") == 2.0

    def test_set_at_key_writes_the_root(self) -> None:
        root = Blackboard.create()
        child = Blackboard.create(root)
        child.set("@g", 3)
        assert root.get("g") == 3
        assert child.get_keys() == []

    def test_set_remapped_key_writes_the_parent_with_its_type_lock(self) -> None:
        parent = Blackboard.create()
        parent.set("outer", 1)
        child = Blackboard.create(parent)
        child.add_subtree_remapping("inner", "outer")
        child.set("inner", 2)
        assert parent.get("outer") == 2
        with pytest.raises(BlackboardError):
            child.set("inner", "x")

    def test_set_missing_remapped_key_creates_it_in_the_parent(self) -> None:
        parent = Blackboard.create()
        child = Blackboard.create(parent)
        child.add_subtree_remapping("inner", "outer")
        child.set("inner", 2.5)
        assert parent.get("outer") == 2.5
        assert child.get_keys() == []


class TestCopyInto:
    @pytest.mark.parametrize(
        ("value", "current", "expected"),
        [
            (5, EMPTY, 5),
            ("x", EMPTY, "x"),
            (2.0, 7, 2),
            (3, 1.5, 3.0),
            (True, 7, 1),
            (1, True, True),
            (0.0, False, False),
            (2, Color.RED, Color.GREEN),
            ("b", "a", "b"),
            ([1], [2], [1]),
        ],
    )
    def test_copy_into_converts_to_the_destination_kind(
        self, value: object, current: object, expected: object
    ) -> None:
        result = copy_into(value, current)
        assert result == expected
        assert type(result) is type(expected)

    @pytest.mark.parametrize(
        ("value", "current", "message"),
        [
            (2.5, 7, "Invalid floating point to integer conversion"),
            (float("nan"), 7, "Invalid floating point to integer conversion"),
            (9.3e18, 7, "Invalid floating point to integer conversion"),
            (2**53, 1.5, "Loss of precision"),
            ("5", 7, "Any::copyInto fails"),
            (5, "x", "Any::copyInto fails"),
            (2, True, "Implicit casting to bool is not allowed"),
            (9, Color.RED, "not a valid Color"),
        ],
    )
    def test_copy_into_refuses(self, value: object, current: object, message: str) -> None:
        with pytest.raises(ValueError, match=message):
            copy_into(value, current)


@pytest.mark.parametrize(
    ("declared", "strong", "name"),
    [
        (None, False, "any"),
        (object, False, "any"),
        (int, True, "int"),
        (list[int], True, "list[int]"),
    ],
)
def test_type_helpers(declared: object, strong: bool, name: str) -> None:
    assert is_strongly_typed(declared) is strong
    assert type_name(declared) == name
