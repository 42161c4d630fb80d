"""The exporter's watch list: variables, registers and I/O bytes named in the config's ``watch``.

Only numbers become samples: B, I, D, R variables, M registers and IO bytes (and each byte's 8
signals, #20010..#20017: PromQL has no bit operators). S (text) and positions (P, BP, EX) are
refused when the exporter starts, with what to do instead. Names come from the controller's name
files (hses_tui.context) where they exist.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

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


def _signal_names(names: Any, byte: int) -> tuple[str, ...]:
    try:
        found = names.byte_names(byte) if names is not None else ()
    except P.InvalidRequest:  # a byte without signal numbers (IO0000)
        found = ()
    return tuple((found[bit] if bit < len(found) else None) or "" for bit in range(8))


async def read_watch(client: Any, items: Sequence[WatchItem], names: Any = None) -> tuple[Watched, ...]:
    """Every watched value; ``names`` (a hses_tui.context.Names, or None) gives their names."""
    out = []
    for item in items:
        values = await client.read_range(item.var, item.start, item.count)
        for n, value in enumerate(values):
            address = P.Address(item.var, item.start + n)
            if item.var is not VarType.IO:
                name = names.name_of(address) if names is not None else None
                out.append(Watched(str(address), "variable", name or "", float(value)))
                continue
            out.append(Watched(str(address), "io", "", float(value)))
            byte = address.index
            for bit, name in enumerate(_signal_names(names, byte)):
                out.append(Watched(f"#{byte * 10 + bit:05d}", "signal", name, float(value >> bit & 1)))
    return tuple(out)
