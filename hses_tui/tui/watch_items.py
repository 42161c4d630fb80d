"""What the Dashboard's watch list holds and how it is read (issue 11 §3). No Textual here.

An item is a variable or register (``D010``, ``P005``, ``M010``), an I/O byte (``IO1001``) or one
signal (``#20010``, read through its byte, PROTOCOL.md §8). The config's ``watch`` list uses the
same words (it also holds ranges, ``B005-B009``, which become one item per address).
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

from hses_tui.context import Signal, looks_like_signal, parse_signal
from hses_tui.protocol import Address, ControllerError, InvalidRequest, VarType, parse_address, parse_range

from .values import UNDEFINED_POSITION, Unavailable

Item = Address | Signal

#: Most items a watch list holds: each is one request a round.
MAX_ITEMS = 32


def parse_item(text: str) -> Item:
    """``"#20010"`` -> Signal, ``"d10"`` -> Address(D, 10); InvalidRequest saying what is accepted."""
    text = text.strip()
    if looks_like_signal(text):
        return parse_signal(text)
    try:
        return parse_address(text)
    except InvalidRequest as error:
        raise InvalidRequest(f"{error}; a watch item is a variable (D010, P005), a register (M010), "
                             "an I/O byte (IO1001) or a signal (#20010)") from None


def parse_items(texts: Iterable[str]) -> tuple[list[Item], list[str]]:
    """The items of the config's ``watch`` texts, duplicates once; and what could not be read."""
    items: list[Item] = []
    problems: list[str] = []
    for text in texts:
        try:
            if "-" in text and not text.strip().startswith("#"):
                var, start, count = parse_range(text)
                found: list[Item] = [Address(var, start + i) for i in range(count)]
            else:
                found = [parse_item(text)]
        except InvalidRequest as error:
            problems.append(str(error))
            continue
        items.extend(i for i in found if i not in items)
    return items[:MAX_ITEMS], problems


def numeric(value: Any) -> float | None:
    """The number a trend can draw (B, I, D, R, M, a byte, a bit); None for text and positions."""
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, (int, float)):
        return float(value)
    return None


def byte_key(signal: Signal) -> str:
    """Where ``read_items`` puts the whole byte of a watched signal."""
    return f"IO{signal.byte:04d}#byte"


async def read_items(client: Any, items: Sequence[Item]) -> dict[str, Any]:
    """Every item's value by its text; one the controller refuses is ``Unavailable`` (the others are
    still read). A lost answer raises (NoAnswer): the whole list is then stale, not half new."""
    values: dict[str, Any] = {}
    bytes_read: dict[int, Any] = {}
    for item in items:
        if isinstance(item, Signal):
            if item.byte not in bytes_read:
                bytes_read[item.byte] = await _one(client, VarType.IO, item.byte)
            byte = bytes_read[item.byte]
            values[byte_key(item)] = byte  # a toggle writes the whole byte (§8)
            values[str(item)] = byte if isinstance(byte, Unavailable) else byte >> item.bit & 1
        else:
            values[str(item)] = await _one(client, item.var, item.index)
    return values


async def _one(client: Any, var: VarType, index: int) -> Any:
    try:
        return await client.read_variable(var, index)
    except ControllerError as error:
        return Unavailable(error.meaning, undefined=error.code == UNDEFINED_POSITION)
