"""One panel's latest value and how fresh it is.

A value on screen is right and fresh, or visibly not: each panel keeps the monotonic time of its
last good read and the reason of its last failure, so its age does not follow any other panel's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

__all__ = ["Reading", "stale_after"]


def stale_after(interval: float) -> float:
    """Data older than this is stale: three missed rounds, at least 2 s."""
    return max(3 * interval, 2.0)


@dataclass(frozen=True)
class Reading:
    """``value``: the last good value (None before the first). ``at``: monotonic time of that read.
    ``failed_at`` / ``problem``: the last failure since then ("no answer to the B000-B015 read"),
    cleared by the next good read."""

    value: Any = None
    at: float | None = None
    failed_at: float | None = None
    problem: str = ""

    def good(self, value: Any, at: float) -> "Reading":
        return Reading(value, at)

    def failed(self, problem: str, at: float) -> "Reading":
        """The value is kept (shown dimmed, with the reason); its age goes on growing."""
        return replace(self, failed_at=at, problem=problem)

    @property
    def ok(self) -> bool:
        """Read at least once, and the last read did not fail."""
        return self.at is not None and not self.problem

    def age(self, now: float) -> float | None:
        """Seconds since the last good read, or None if there never was one."""
        return None if self.at is None else max(0.0, now - self.at)

    def stale(self, now: float, after: float) -> bool:
        """Never read, older than ``after`` seconds, or the last read failed."""
        age = self.age(now)
        return age is None or age > after or bool(self.problem)

    def describe(self, now: float, after: float) -> str:
        """"" when fresh; else the words for the panel's header: "STALE 12 s: no answer to ..."."""
        if not self.stale(now, after):
            return ""
        age = self.age(now)
        if age is None:
            head = "NOT READ YET"
        else:
            head = f"STALE {age:.0f} s" if age >= 1 else "STALE"
        return f"{head}: {self.problem}" if self.problem else head
