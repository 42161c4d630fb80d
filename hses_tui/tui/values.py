"""Showing controller values in the operator's units, literally (controller text is never markup)."""

from __future__ import annotations

import math
from typing import Any

from hses_tui.protocol import BasePosition, Position


class Unavailable:
    """A variable the controller would not give: undefined P/BP/EX (0xB001) or refused."""

    def __init__(self, reason: str, undefined: bool = False) -> None:
        self.reason = reason
        self.undefined = undefined

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Unavailable) and other.undefined == self.undefined and (
            self.undefined or other.reason == self.reason)

    def __hash__(self) -> int:
        return hash(self.undefined)

    def __str__(self) -> str:
        return "(undefined)" if self.undefined else f"(not readable: {self.reason})"


UNDEFINED_POSITION = 0xB001


def show_value(value: Any) -> str:
    """One-line display of a variable value: numbers, text, positions with their frame and units."""
    if value is None:
        return "-"
    if isinstance(value, Unavailable):
        return str(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, Position):
        decimals = (3, 3, 3, 4, 4, 4, 4, 4) if value.frame.cartesian else (0,) * 8
        axes = " ".join(f"{v:.{d}f}" for v, d in zip(value.values(), decimals))
        extra = f" tool {value.tool}"
        if value.frame.cartesian:
            extra += f" user {value.user_frame} fig {int(value.figure)}"
        return f"{value.frame_label} {axes}{extra}"  # with the raw type number (18/19 disputed, §4.2)
    if isinstance(value, BasePosition):
        scale = 3 if value.frame.cartesian else 0
        return f"{value.frame.name} " + " ".join(f"{v:.{scale}f}" for v in value.values())
    return str(value)


def same_value(a: Any, b: Any) -> bool:
    """Equality for compare-on-confirm and read-back (text by its bytes, numbers by value; an R
    variable holding NaN is the same NaN when read again, though NaN != NaN)."""
    raw_a, raw_b = getattr(a, "raw", None), getattr(b, "raw", None)
    if raw_a is not None and raw_b is not None:
        return raw_a.rstrip(b"\0") == raw_b.rstrip(b"\0")
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b
