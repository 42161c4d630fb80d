"""What the exporter knows of one controller at one moment: immutable, so that a scrape (on the
HTTP server's thread) reads a consistent picture while the session (on the asyncio loop) moves on.

The readings are the session's own (hses_tui.session.Reading: the last good value, when it was
read, the last failure); the collector decides from them what may be exported as current
(docs/EXPORTER.md, "Stale data").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from hses_tui.session import Reading

#: The readings exported, by their session panel names.
READINGS = ("status", "job", "alarms", "positions", "torque", "watch")


@dataclass(frozen=True)
class Watched:
    """One watched variable or I/O byte: its address in the pendant's words and its name."""

    address: str  # "D005", "IO1001"
    kind: str  # "variable" or "io"
    name: str = ""  # from the controller's name files, "" where it has none
    value: float = 0.0


@dataclass(frozen=True)
class AxisGroup:
    """A control group's per-axis values: names (S, L, U...) and one number per named axis."""

    group: str
    axes: tuple[str, ...]
    values: tuple[float, ...]


@dataclass(frozen=True)
class ControllerSnapshot:
    """Everything exported for one controller (the ``controller`` label is ``name``)."""

    name: str
    address: str = ""
    link: str = "OFFLINE"
    link_changes: int = 0
    rounds: int = 0
    stats: Mapping[str, float | int | None] = field(default_factory=dict)
    model: str = ""
    software: str = ""
    readings: Mapping[str, Reading] = field(default_factory=dict)
    cycle_started: float | None = None  # time.time() when the latest cycle start was seen
    stale_after: float = 2.0  # seconds after which a reading is not current (the session's rule)
    names: int = 0  # names known from the name files
    names_source: str = "none"  # where they came from: controller, cache, local (joined by +)

    def reading(self, name: str) -> Reading:
        return self.readings.get(name) or Reading()
