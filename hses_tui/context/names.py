"""The controller's own names: address -> name and name -> address, for variables and I/O signals.

Built from what ``ionames`` / ``varnames`` parsed. Lookups by name ignore case (the pendant's
names are upper case, an operator types either). An I/O byte (``IO2001``) has the names of its 8
signals; a single signal (``#20010``) has one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Iterator, Mapping

from hses_tui.protocol import Address, InvalidRequest, VarType

from .signals import Signal

Target = Address | Signal


class AmbiguousName(InvalidRequest):
    """A name given to more than one address: the caller must use the address."""


def _key(name: str) -> str:
    return name.strip().casefold()


@dataclass
class Names:
    """Names of one controller. ``source`` says where they came from, for the screen to show."""

    variables: dict[Address, str] = field(default_factory=dict)
    signals: dict[Signal, str] = field(default_factory=dict)
    source: str = "none"
    _by_name: dict[str, list[Target]] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self._index()

    def _index(self) -> None:
        self._by_name.clear()
        for target, name in self.items():
            self._by_name.setdefault(_key(name), []).append(target)

    @classmethod
    def combine(cls, parts: Iterable["Names"], source: str = "") -> "Names":
        """Several files' names in one lookup (later parts win for the same address)."""
        merged = cls(source=source)
        for part in parts:
            merged.variables.update(part.variables)
            merged.signals.update(part.signals)
        merged._index()
        return merged

    # ---------------------------------------------------------------- address -> name
    def name_of(self, target: Target) -> str | None:
        """The name of a variable, register or single signal; None if it has none. For an I/O
        byte (Address IO) use ``byte_names``."""
        if isinstance(target, Signal):
            return self.signals.get(target)
        return self.variables.get(target)

    def byte_names(self, byte: int) -> tuple[str | None, ...]:
        """The names of the 8 signals of an I/O byte, bit 0 first (§5.9)."""
        return tuple(self.signals.get(Signal(byte * 10 + bit)) for bit in range(8))

    def label(self, target: Target) -> str:
        """``"B010 PART_COUNT"``, or the bare address when it has no name."""
        name = self.name_of(target)
        return f"{target} {name}" if name else str(target)

    # ---------------------------------------------------------------- name -> address
    def find(self, name: str) -> list[Target]:
        """Every address with this name (case-insensitive), sorted; empty if none."""
        return sorted(self._by_name.get(_key(name), []), key=_order)

    def lookup(self, name: str) -> Target | None:
        """The one address with this name, None if none; AmbiguousName if several share it."""
        found = self.find(name)
        if len(found) > 1:
            raise AmbiguousName(f"the name {name!r} is used by " + ", ".join(map(str, found)) +
                                "; give the address instead")
        return found[0] if found else None

    def search(self, text: str) -> list[tuple[Target, str]]:
        """Addresses whose name contains ``text`` (case-insensitive), in address order: a filter."""
        needle = _key(text)
        return sorted(((t, n) for t, n in self.items() if needle in n.casefold()),
                      key=lambda item: _order(item[0]))

    # ---------------------------------------------------------------- the whole table
    def items(self) -> Iterator[tuple[Target, str]]:
        yield from self.variables.items()
        yield from self.signals.items()

    def __len__(self) -> int:
        return len(self.variables) + len(self.signals)

    def __bool__(self) -> bool:
        return len(self) > 0

    def as_dict(self) -> dict[str, dict[str, str]]:
        return {"variables": {str(a): n for a, n in sorted(self.variables.items(), key=lambda i: _order(i[0]))},
                "signals": {str(s): n for s, n in sorted(self.signals.items())}}


_VAR_ORDER: Mapping[VarType, int] = {v: n for n, v in enumerate(VarType)}


def _order(target: Target) -> tuple[int, int]:
    if isinstance(target, Signal):
        return (len(_VAR_ORDER), target.logical)
    return (_VAR_ORDER[target.var], target.index)
