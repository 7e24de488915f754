"""Blackboards to JSON and back (BT.CPP include/behaviortree_cpp/json_export.h,
src/json_export.cpp, ``ExportBlackboardToJSON``, ``ExportTreeToJSON`` and their imports).

The JSON is BT.CPP's, so that Groot2 shows an aiobt blackboard and a snapshot moves between
the two engines::

    exporter = JsonExporter()
    exporter.register_type(Pose2D)                    # {"__type": "Pose2D", "x": .., "y": ..}
    snapshot = export_tree_to_json(tree, exporter)    # {"MainTree": {...}, "sub": null}
    json.dumps(snapshot, indent=2, sort_keys=True)    # BT.CPP's dump(2), byte for byte
    import_tree_from_json(snapshot, other_tree, exporter)

Values, from Python to JSON:

=====================================  ===============================================
``str``, ``int``, ``float``            string, integer, number (NaN and infinities: ``null``,
                                       as nlohmann writes them)
``bool``                               ``true`` / ``false``
an ``IntEnum`` (``NodeStatus``...)     its integer
``list`` / ``tuple``                   an array of the converted items
a registered type                      ``{"__type": "<name>", <its fields>}``
a ``dict`` with string keys            an object of the converted values (no ``__type``)
an empty entry, ``None``, anything     ``null`` (BT.CPP writes ``null`` for a type it cannot
else                                   convert)
=====================================  ===============================================

and back: string, integer, number and boolean to ``str``, ``int``, ``float``, ``bool``;
an array to a ``list``; an object with a ``__type`` to the registered type; an object
without one to a ``dict``; ``null`` to an empty entry.

Differs from BT.CPP: a ``bool`` is ``true``/``false`` (BT.CPP's Any stores a C++ bool as an
integer and writes ``1``); importing a value of an unknown ``__type`` or one the entry's type
refuses raises (BT.CPP skips it silently); an object without ``__type`` is a ``dict`` (BT.CPP
refuses it); ``import_tree_from_json`` assigns each blackboard by its instance name (BT.CPP
assigns them by position in the alphabetical order of the names, swapping them).
"""

from __future__ import annotations

__all__ = (
    "JsonExporter",
    "JsonValue",
    "default_exporter",
    "export_blackboard_to_json",
    "export_tree_to_json",
    "import_blackboard_from_json",
    "import_tree_from_json",
    "register_json_type",
)

import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from .blackboard import EMPTY
from .errors import JSONConversionError

if TYPE_CHECKING:
    from .blackboard import Blackboard
    from .tree import Tree

#: What ``json.dumps`` takes: ``None``, ``bool``, ``int``, ``float``, ``str``, lists, dicts.
JsonValue = Any
T = TypeVar("T")

_TYPE_KEY = "__type"


@dataclasses.dataclass(frozen=True)
class _Converter:
    name: str
    cls: type[Any]
    to_json: Callable[[Any], Mapping[str, JsonValue]]
    from_json: Callable[[Mapping[str, Any]], Any]


class JsonExporter:
    """The registry of custom types (BT.CPP ``JsonExporter``), and the conversions.

    ``default_exporter`` is the one the module functions use when none is given.
    """

    def __init__(self) -> None:
        self._by_class: dict[type[Any], _Converter] = {}
        self._by_name: dict[str, _Converter] = {}

    def register_type(
        self,
        cls: type[T],
        type_name: str | None = None,
        *,
        to_json: Callable[[T], Mapping[str, JsonValue]] | None = None,
        from_json: Callable[[Mapping[str, Any]], T] | None = None,
    ) -> None:
        """Write instances of ``cls`` as ``{"__type": type_name, ...fields}`` and read them back.

        Args:
            cls: the type (its subclasses are not included).
            type_name: the ``__type`` (BT.CPP: the C++ type name); default ``cls.__name__``.
            to_json: the fields of an instance, as a mapping (its values are converted in
                turn); default for a dataclass: its fields.
            from_json: an instance from the fields (converted already, ``__type`` removed);
                default for a dataclass: ``cls(**fields)``.

        Raises:
            JSONConversionError: ``cls`` is not a dataclass and a function is missing, or the
                name is taken by another type.
        """
        name = type_name or cls.__name__
        if to_json is None or from_json is None:
            if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
                raise JSONConversionError(
                    f"register_type({cls.__name__}): give to_json and from_json (only a "
                    "dataclass has default ones)"
                )
            fields = [field.name for field in dataclasses.fields(cls)]
            to_json = to_json or (lambda value: {f: getattr(value, f) for f in fields})
            from_json = from_json or (lambda data: cls(**data))
        other = self._by_name.get(name)
        if other is not None and other.cls is not cls:
            raise JSONConversionError(
                f"the JSON type name '{name}' is already registered for {other.cls.__name__}"
            )
        converter = _Converter(name, cls, to_json, from_json)
        self._by_class[cls] = converter
        self._by_name[name] = converter

    @property
    def type_names(self) -> list[str]:
        """The registered ``__type`` names, sorted."""
        return sorted(self._by_name)

    # -- Python -> JSON ---------------------------------------------------------------------------
    def to_json(self, value: object) -> JsonValue:
        """``value`` as a JSON value (see the module docstring); ``None`` when it has none."""
        if value is None or value is EMPTY:
            return None
        if isinstance(value, str):
            return value
        if isinstance(value, bool):
            return value
        if isinstance(value, int):
            return int(value)  # an IntEnum as its number
        if isinstance(value, float):
            return value if math.isfinite(value) else None
        if isinstance(value, (list, tuple)):
            return [self.to_json(item) for item in value]
        converter = self._by_class.get(type(value))
        if converter is not None:
            fields = converter.to_json(value)
            return {_TYPE_KEY: converter.name, **{k: self.to_json(v) for k, v in fields.items()}}
        if isinstance(value, dict) and all(isinstance(key, str) for key in value):
            return {key: self.to_json(item) for key, item in value.items()}
        return None

    # -- JSON -> Python ---------------------------------------------------------------------------
    def from_json(self, data: JsonValue) -> object:
        """A Python value from a JSON value; ``null`` gives ``EMPTY``.

        Raises:
            JSONConversionError: an object's ``__type`` is not a string, or not registered.
        """
        if data is None:
            return EMPTY
        if isinstance(data, (str, bool, int, float)):
            return data
        if isinstance(data, list):
            return [self.from_json(item) for item in data]
        if isinstance(data, dict):
            if _TYPE_KEY not in data:
                return {str(key): self.from_json(item) for key, item in data.items()}
            name = data[_TYPE_KEY]
            if not isinstance(name, str):
                raise JSONConversionError("Invalid '__type' (must be string)")
            converter = self._by_name.get(name)
            if converter is None:
                known = ", ".join(self.type_names) or "none"
                raise JSONConversionError(
                    f"Type not found in registered list: '{name}' (registered: {known})"
                )
            fields = {k: self.from_json(v) for k, v in data.items() if k != _TYPE_KEY}
            try:
                return converter.from_json(fields)
            except (TypeError, ValueError, KeyError) as exc:
                raise JSONConversionError(
                    f"cannot build a {name} from {sorted(fields)}: {exc}"
                ) from exc
        raise JSONConversionError(f"not a JSON value: {data!r}")


#: The exporter the functions below use when none is given (BT.CPP's global one).
default_exporter = JsonExporter()


def register_json_type(
    cls: type[T],
    type_name: str | None = None,
    *,
    to_json: Callable[[T], Mapping[str, JsonValue]] | None = None,
    from_json: Callable[[Mapping[str, Any]], T] | None = None,
) -> None:
    """``default_exporter.register_type(...)`` (BT.CPP ``RegisterJsonDefinition<T>()``)."""
    default_exporter.register_type(cls, type_name, to_json=to_json, from_json=from_json)


def export_blackboard_to_json(
    blackboard: Blackboard, exporter: JsonExporter | None = None
) -> JsonValue:
    """The blackboard's own entries (not its parent's) as a JSON object, ``None`` when it has
    none (BT.CPP ``ExportBlackboardToJSON``)."""
    exporter = exporter or default_exporter
    keys = blackboard.get_keys()
    if not keys:
        return None
    result: dict[str, JsonValue] = {}
    for key in keys:
        entry = blackboard.get_entry(key)
        result[key] = None if entry is None else exporter.to_json(entry.value)
    return result


def import_blackboard_from_json(
    data: JsonValue, blackboard: Blackboard, exporter: JsonExporter | None = None
) -> None:
    """Write each member of the JSON object ``data`` into ``blackboard`` (BT.CPP
    ``ImportBlackboardFromJSON``): a missing entry is created, an existing one written with
    the blackboard's type rules (through remapping, like ``set``); ``null`` empties it.

    Raises:
        JSONConversionError: ``data`` is not an object, or a value cannot be converted.
        BlackboardError: an entry's type refuses the value.
    """
    if data is None:
        return
    if not isinstance(data, dict):
        raise JSONConversionError(
            f"a blackboard is imported from a JSON object (got {type(data).__name__})"
        )
    exporter = exporter or default_exporter
    for key, item in data.items():
        try:
            value = exporter.from_json(item)
        except JSONConversionError as exc:
            raise JSONConversionError(f"blackboard entry [{key}]: {exc}") from exc
        if value is EMPTY:
            entry = blackboard.get_entry(key) or blackboard.create_entry(key)
            entry.value = EMPTY
            entry.sequence_id += 1
        else:
            blackboard.set(key, value)


def _subtree_name(instance_name: str, tree_id: str) -> str:
    return instance_name or tree_id


def export_tree_to_json(tree: Tree, exporter: JsonExporter | None = None) -> dict[str, JsonValue]:
    """Every blackboard of ``tree``, by instance name (the main tree by its ID) (BT.CPP
    ``ExportTreeToJSON``)."""
    return {
        _subtree_name(info.instance_name, info.tree_id): export_blackboard_to_json(
            info.blackboard, exporter
        )
        for info in tree.subtrees
    }


def import_tree_from_json(
    data: JsonValue, tree: Tree, exporter: JsonExporter | None = None
) -> None:
    """Import an ``export_tree_to_json`` snapshot into ``tree``, each blackboard into the
    instance of the same name (the main tree: its ID). Instances the snapshot does not name
    are left alone; a ``null`` blackboard imports nothing.

    Raises:
        JSONConversionError: ``data`` is not an object, or names an instance the tree lacks.
        BlackboardError: an entry's type refuses a value.
    """
    if not isinstance(data, dict):
        raise JSONConversionError(
            f"a tree is imported from a JSON object (got {type(data).__name__})"
        )
    blackboards = {
        _subtree_name(info.instance_name, info.tree_id): info.blackboard for info in tree.subtrees
    }
    unknown = [name for name in data if name not in blackboards]
    if unknown:
        raise JSONConversionError(
            f"the snapshot names blackboards the tree does not have: "
            f"{', '.join(repr(n) for n in unknown)} (the tree has: "
            f"{', '.join(repr(n) for n in blackboards)})"
        )
    for name, members in data.items():
        _import_named(name, members, blackboards[name], exporter)


def _import_named(
    name: str, members: JsonValue, blackboard: Blackboard, exporter: JsonExporter | None
) -> None:
    try:
        import_blackboard_from_json(members, blackboard, exporter)
    except JSONConversionError as exc:
        raise JSONConversionError(f"blackboard '{name}': {exc}") from exc
