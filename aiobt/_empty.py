"""EMPTY, the value of a blackboard entry that exists but was never written.

Its own module so that ``convert`` (which must not import the blackboard) can recognise it;
users import it from :mod:`aiobt.blackboard`.
"""

from __future__ import annotations

__all__ = ("EMPTY",)

from typing import Any, Final, final


@final
class _Empty:
    """The type of :data:`EMPTY`."""

    __slots__ = ()
    _instance: _Empty | None = None

    def __new__(cls) -> _Empty:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "EMPTY"

    def __reduce__(self) -> str:
        return "EMPTY"

    def __bool__(self) -> bool:
        return False


#: The value of an entry that exists but was never written.
EMPTY: Final[Any] = _Empty()
