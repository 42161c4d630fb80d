"""What the trends draw: for each value, samples taken only from good reads (issue 11 §5).

A sample is (the monotonic time of the read, the value), added once per read (the same read is
never counted twice) and at most once every 2 s, so two hours fit in 3600 samples whatever the
poll rate (and a Dashboard sparkline moves, costing bytes over SSH, once every 2 s: bench 5). Nothing is carried forward over a gap: while a part is not read, its trend does not
grow, and the Trends view's time axis shows the real times of the samples. No Textual here.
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
    _last_read: float | None = None

    def add(self, at: float, value: float) -> bool:
        """Take the value of a read made at ``at``; False when it was not kept (the same read
        again, too soon after the last sample, or not a finite number)."""
        if at == self._last_read or not math.isfinite(value):
            return False
        if self.samples and at - self.samples[-1][0] < SPACING:
            return False
        self._last_read = at
        self.samples.append((at, float(value)))
        return True

    def values(self, last: int | None = None) -> list[float]:
        """The newest ``last`` values (all of them when None), oldest first."""
        data = [v for _, v in self.samples]
        return data[-last:] if last else data

    def since(self, start: float) -> list[tuple[float, float]]:
        return [(t, v) for t, v in self.samples if t >= start]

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
