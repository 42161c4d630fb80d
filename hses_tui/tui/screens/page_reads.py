"""What the Variables and I/O screens read in the poll loop: a page of consecutive addresses, or
the scattered ones a name filter found, one plural read per run of consecutive addresses
(PROTOCOL.md §6: a plural read covers one type, consecutive indexes)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence, TypeVar

from hses_tui.protocol import Address, ControllerError, VarType

from ..values import UNDEFINED_POSITION, Unavailable

T = TypeVar("T")


@dataclass
class VariablePage:
    """One page of values of one type, as read."""

    var: VarType
    start: int
    values: list[Any]


@dataclass
class IOPage:
    """Values of one page of I/O bytes."""

    area: str
    start: int
    values: list[int]


@dataclass
class FoundPage:
    """A page of what a name filter found (variables or I/O bytes), as read; ``text`` and
    ``start`` say which filter and page it answers."""

    text: str
    start: int
    found: list[Any]
    values: list[Any]


def runs(items: Sequence[T], follows: Callable[[T, T], bool]) -> list[list[T]]:
    """``items`` in runs where each ``follows`` the one before: each run is one plural read."""
    grouped: list[list[T]] = []
    for item in items:
        if grouped and follows(grouped[-1][-1], item):
            grouped[-1].append(item)
        else:
            grouped.append([item])
    return grouped


def next_variable(a: Address, b: Address) -> bool:
    return a.var is b.var and a.index + 1 == b.index


async def read_one(client: Any, var: VarType, index: int) -> Any:
    """One variable, or Unavailable when the controller refuses it (undefined position...)."""
    try:
        return await client.read_variable(var, index)
    except ControllerError as error:
        return Unavailable(error.meaning, undefined=error.code == UNDEFINED_POSITION)


async def read_variables(client: Any, addresses: list[Address]) -> list[Any]:
    """The values of scattered variables, a plural read per run (one by one where refused: one
    undefined P/BP/EX, 0xB001, fails the whole plural read)."""
    values: list[Any] = []
    for run in runs(addresses, next_variable):
        var, first = run[0].var, run[0].index
        try:
            values += list(await client.read_range(var, first, len(run)))
        except ControllerError:
            values += [await read_one(client, var, a.index) for a in run]
    return values


async def read_bytes(client: Any, found: list[int]) -> list[int]:
    """The values of scattered I/O bytes: one plural read per run of consecutive bytes."""
    values: list[int] = []
    for run in runs(found, lambda a, b: a + 1 == b):
        values += list(await client.read_range(VarType.IO, run[0], len(run)))
    return values
