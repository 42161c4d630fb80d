"""Rounds into a recording: only what changed, a full snapshot every ``snapshot_s`` seconds.

The round trip changes every round by a fraction of a millisecond; it is kept when it moved by
more than a quarter (or 2 ms), so an idle cell writes almost nothing between
snapshots. Everything else is recorded exactly when it differs from the last recorded value.
"""

from __future__ import annotations

import time
from typing import Any

from .writer import RecordingError, RecordingWriter


def _rtt_moved(old: Any, new: Any) -> bool:
    if old is None or new is None:
        return old is not new
    return abs(new - old) > max(2.0, 0.25 * old)


class Recorder:
    """Feeds rounds (``add(t, fields)``) into a RecordingWriter."""

    def __init__(self, writer: RecordingWriter, snapshot_s: float = 10.0) -> None:
        if snapshot_s <= 0:
            raise ValueError("snapshot_s must be positive")
        self.writer = writer
        self.snapshot_s = snapshot_s
        self.rounds = 0
        self.lost = 0
        self._last: dict[str, Any] = {}
        self._next_snapshot: float | None = None

    def add(self, t: float, fields: dict[str, Any]) -> None:
        """Record one round read at wall-clock time ``t`` (epoch seconds)."""
        self.rounds += 1
        if fields.get("lost"):
            self.lost += 1
        if self._next_snapshot is None or t >= self._next_snapshot or t < self._next_snapshot - 2 * self.snapshot_s:
            self._next_snapshot = t + self.snapshot_s
            self._last = dict(fields)
            self.writer.write({"t": round(t, 3), "snap": 1, **fields}, snapshot=True)
            return
        changes: dict[str, Any] = {}
        for key, value in fields.items():
            old = self._last.get(key)
            if key == "rtt_ms":
                if _rtt_moved(old, value):
                    changes[key] = value
            elif key == "values" and isinstance(value, dict) and isinstance(old, dict):
                moved = {k: v for k, v in value.items() if old.get(k, ...) != v}
                if moved:
                    changes[key] = moved
            elif key not in self._last or old != value:
                changes[key] = value
        for key in self._last.keys() - fields.keys():
            if key != "lost" and self._last[key] is not None:
                changes[key] = None  # no longer read: not known from now on
        if "lost" in self._last and "lost" not in fields:
            changes["lost"] = None
        if not changes:
            self.writer.tick()  # nothing new, but what came before goes to disk on time
            return
        for key, value in changes.items():
            if key == "values" and isinstance(value, dict) and isinstance(self._last.get("values"), dict):
                self._last["values"] = {**self._last["values"], **value}
            else:
                self._last[key] = value
        self.writer.write({"t": round(t, 3), **changes})

    def close(self, why: str = "stopped") -> None:
        self.writer.close({"t": round(time.time(), 3), "end": why, "rounds": self.rounds,
                           "lost": self.lost})


__all__ = ["Recorder", "RecordingError"]
