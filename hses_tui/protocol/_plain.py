"""What ``@dataclass`` generated for a value class, written once: ``==``, ``repr``, frozenness.

Importing ``dataclasses`` (with inspect, ast, dis, tokenize) was a fifth of ``status --json``'s
start-up, and each dataclass generates its methods from source at class creation (issue 14).
A class lists its fields in ``_FIELDS`` (in the dataclass's order; ``__slots__`` too) and
writes its own ``__init__``; these bases generate nothing. ``cli/output.py`` prints a value's
``_FIELDS`` as a JSON object, as it printed a dataclass's fields.
"""

from __future__ import annotations

from typing import Any

_set = object.__setattr__


class Plain:
    """A mutable value: ``==`` (same class, same fields), ``repr``; unhashable (as eq=True)."""

    __slots__ = ()
    _FIELDS: tuple[str, ...] = ()

    def _values(self) -> tuple:
        return tuple([getattr(self, name) for name in self._FIELDS])

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._values() == other._values()  # type: ignore[attr-defined]

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"{type(self).__qualname__}(" + ", ".join(
            f"{name}={getattr(self, name)!r}" for name in self._FIELDS) + ")"


class Frozen(Plain):
    """A frozen value: assigning refuses (an AttributeError, as the dataclass's), hashable.
    Its ``__init__`` sets the fields with ``_plain._set`` (``object.__setattr__``)."""

    __slots__ = ()

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"cannot assign to field {name!r}: {type(self).__name__} is frozen")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"cannot delete field {name!r}: {type(self).__name__} is frozen")

    def __hash__(self) -> int:
        return hash(self._values())

    def __reduce__(self) -> tuple:
        # copy and pickle would set __slots__ through the refusing __setattr__: rebuild instead.
        return type(self), self._values()
