"""Time for the app, injectable so tests and snapshots are deterministic."""

from __future__ import annotations

import time
from datetime import datetime, timezone


class Clock:
    """Real time: ``monotonic()`` for data age and round trips, ``now()`` for log lines."""

    def monotonic(self) -> float:
        return time.monotonic()

    def now(self) -> datetime:
        return datetime.now(timezone.utc).astimezone()


class FixedClock(Clock):
    """A clock that only moves when told to (tests, snapshots, screenshots)."""

    def __init__(self, at: datetime | None = None, monotonic: float = 1000.0) -> None:
        self._now = at or datetime(2026, 1, 1, 8, 0, 0, tzinfo=timezone.utc)
        self._monotonic = monotonic

    def monotonic(self) -> float:
        return self._monotonic

    def now(self) -> datetime:
        return self._now

    def advance(self, seconds: float) -> None:
        from datetime import timedelta

        self._monotonic += seconds
        self._now += timedelta(seconds=seconds)
