"""The exporter's watch list: variables, registers and I/O bytes named in the config's ``watch``.

Only numbers become samples: B, I, D, R variables, M registers and IO bytes. S (text) and
positions (P, BP, EX) are refused when the exporter starts, with what to do instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from hses_tui import protocol as P
from hses_tui.protocol import VarType

from .snapshot import Watched

NUMERIC = (VarType.B, VarType.I, VarType.D, VarType.R, VarType.M, VarType.IO)
MAX_WATCHED = 1000  # per controller: a watch list is a few dozen values, not a memory dump


@dataclass(frozen=True)
class WatchItem:
    """A run of consecutive addresses of one type, read with the fewest plural requests."""

    var: VarType
    start: int
    count: int


def parse_watch(texts: Sequence[str]) -> tuple[WatchItem, ...]:
    """``["D000", "B005-B009", "IO1001"]`` -> items; InvalidRequest saying what is accepted."""
    items = []
    for text in texts:
        var, start, count = P.parse_range(text)
        if var not in NUMERIC:
            raise P.InvalidRequest(
                f"watch {text}: only numbers can be exported (B, I, D, R, M and IO addresses); "
                "text variables and positions are read with `hses-tui read`")
        items.append(WatchItem(var, start, count))
    if sum(i.count for i in items) > MAX_WATCHED:
        raise P.InvalidRequest(f"the watch list holds more than {MAX_WATCHED} values; export "
                               "what a dashboard or an alert needs")
    return tuple(items)


def addresses(items: Sequence[WatchItem]) -> list[str]:
    return [str(P.Address(i.var, i.start + n)) for i in items for n in range(i.count)]


async def read_watch(client, items: Sequence[WatchItem],
                     names: Mapping[str, str] | None = None) -> tuple[Watched, ...]:
    """Every watched value, with its name from ``names`` (address -> name) where it has one."""
    names = names or {}
    out = []
    for item in items:
        values = await client.read_range(item.var, item.start, item.count)
        kind = "io" if item.var is VarType.IO else "variable"
        for n, value in enumerate(values):
            address = str(P.Address(item.var, item.start + n))
            out.append(Watched(address, kind, names.get(address, ""), float(value)))
    return tuple(out)
