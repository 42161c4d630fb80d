"""What the trends draw: for each value, samples taken only from good reads (issue 11 §5).

A sample is (the monotonic time of the read, the value), added once per read (the same read is
never counted twice) and at most once every 2 s, so two hours fit in 3600 samples whatever the
poll rate (and a Dashboard sparkline moves, costing bytes over SSH, once every 2 s: bench 5). Nothing is carried forward over a gap: while a part is not read, its trend does not
grow, and the Trends view's time axis shows the real times of the samples.

Each series also keeps its latest read (``last``), every read and not only the sampled ones: the
number beside a trend is that, the value the table beside it shows, not a sample up to 2 s old.
A read that brought no number for the value (the part refused, an axis a short answer did not
carry, a watched variable the controller would not give) clears it and says why (``why``), so no
old number stands as the latest. A read older than the last (a replay moved back) drops the
samples after it. No Textual here.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field
from typing import Iterable

#: Samples kept per value: two hours at one every 2 s.
KEEP = 3600
#: The least time between two samples of one value, in seconds.
SPACING = 2.0


@dataclass
class Series:
    """One value's samples, oldest first."""

    label: str
    unit: str = ""
    samples: collections.deque = field(default_factory=lambda: collections.deque(maxlen=KEEP))
    #: Per sample, the (lowest, highest) of the reads from it to the next: the Trends view's min and
    #: max are those of the reads, not only of the samples (a peak between two samples counts).
    extremes: collections.deque = field(default_factory=lambda: collections.deque(maxlen=KEEP))
    _last_read: float | None = None
    #: The latest read's value (None when that read brought none), its time, and why it is None.
    last: float | None = None
    last_at: float | None = None
    why: str = ""

    def add(self, at: float, value: float) -> bool:
        """Take the value of a read made at ``at``; False when it was not kept as a sample (the
        same read again, too soon after the last sample, or not a finite number)."""
        self._back_to(at)
        self.last, self.last_at, self.why = float(value), at, ""
        if at == self._last_read or not math.isfinite(value):
            return False
        if self.samples and at - self.samples[-1][0] < SPACING:
            if at > self._last_read:  # a later read between two samples: into the newest's extremes
                lo, hi = self.extremes[-1]
                self.extremes[-1] = (min(lo, value), max(hi, value))
            return False
        self._last_read = at
        self.samples.append((at, float(value)))
        self.extremes.append((float(value), float(value)))
        return True

    def missing(self, at: float, why: str) -> None:
        """The read made at ``at`` brought no value for this one (``why``: "refused", ...)."""
        self._back_to(at)
        self.last, self.last_at, self.why = None, at, why

    def _back_to(self, at: float) -> None:
        """A read older than the last one (a replay moved back in time): what came after it goes."""
        if self.last_at is None or at >= self.last_at:
            return
        while self.samples and self.samples[-1][0] > at:
            self.samples.pop()
            self.extremes.pop()
        self._last_read = self.samples[-1][0] if self.samples else None

    def values(self, last: int | None = None) -> list[float]:
        """The newest ``last`` values (all of them when None), oldest first."""
        data = [v for _, v in self.samples]
        return data[-last:] if last else data

    def since(self, start: float) -> list[tuple[float, float]]:
        return [(t, v) for t, v in self.samples if t >= start]

    def range_since(self, start: float) -> tuple[float, float] | None:
        """The (lowest, highest) read from the first sample at or after ``start`` on; None if none."""
        kept = [e for (t, _), e in zip(self.samples, self.extremes) if t >= start]
        if not kept:
            return None
        return min(lo for lo, _ in kept), max(hi for _, hi in kept)

    @property
    def latest(self) -> float | None:
        return self.samples[-1][1] if self.samples else None


class Trends:
    """Every trended value by key (``torque S``, ``speed``, ``watch D010``), in the order first seen."""

    def __init__(self) -> None:
        self.series: dict[str, Series] = {}

    def add(self, key: str, at: float, value: float, unit: str = "", label: str = "") -> bool:
        series = self.series.get(key)
        if series is None:
            series = self.series[key] = Series(label or key, unit)
        return series.add(at, value)

    def missing(self, key: str, at: float, why: str) -> None:
        """A read that brought no value for ``key`` (a value never trended has nothing to mark)."""
        series = self.series.get(key)
        if series is not None:
            series.missing(at, why)

    def get(self, key: str) -> Series | None:
        return self.series.get(key)

    def keys(self, prefix: str = "") -> list[str]:
        return [k for k in self.series if k.startswith(prefix)]

    def drop(self, keys: Iterable[str]) -> None:
        for key in keys:
            self.series.pop(key, None)


def span_words(seconds: float) -> str:
    """``45 s``, ``3 min``, ``1 h 5 min``: how much time a trend covers."""
    seconds = max(0.0, seconds)
    if seconds < 90:
        return f"{seconds:.0f} s"
    minutes = round(seconds / 60)
    return f"{minutes} min" if minutes < 60 else f"{minutes // 60} h {minutes % 60} min"
