"""Single I/O signals the pendant's way (``#20010``), and how they sit in HSES I/O bytes (PROTOCOL.md §8).

A signal's logical number is ``byte × 10 + bit``: #20010 is bit 0 of I/O byte 2001. HSES reads and
writes whole bytes (0x78 / 0x300), so a signal is always read through its byte.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from hses_tui.protocol import InvalidRequest

_SIGNAL = re.compile(r"^#(\d{1,5})$")


@dataclass(frozen=True, order=True)
class Signal:
    """One I/O signal, ``#00010`` (general input 1) .. ``#99997``."""

    logical: int

    def __post_init__(self) -> None:
        if not 10 <= self.logical <= 99999 or self.logical % 10 > 7:
            raise InvalidRequest(f"#{self.logical:05d} is not an I/O signal: the last digit is the bit "
                                 "0-7 of an I/O byte (#00010 .. #99997)")

    @property
    def byte(self) -> int:
        """The HSES I/O instance (byte) holding this signal (§8: instance = logical ÷ 10)."""
        return self.logical // 10

    @property
    def bit(self) -> int:
        return self.logical % 10

    def __str__(self) -> str:
        return f"#{self.logical:05d}"


def parse_signal(text: str) -> Signal:
    """``"#20010"`` -> Signal(20010); InvalidRequest otherwise."""
    match = _SIGNAL.match(text.strip())
    if not match:
        raise InvalidRequest(f"{text!r} is not an I/O signal (#00010, #20010, ...)")
    return Signal(int(match.group(1)))


def looks_like_signal(text: str) -> bool:
    return bool(_SIGNAL.match(text.strip()))
