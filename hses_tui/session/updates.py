"""What a session learns, as plain frozen values: from its poller, or from a recording.

``ControllerSession.apply(update)`` takes any of them; listeners get the same objects after the
session has taken them in. ``at`` is the session clock's monotonic time of the read.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["StatusRead", "AlarmsRead", "PanelRead", "ReadFailed", "LinkChanged", "Detected",
           "Problem", "Event", "Update"]


@dataclass(frozen=True)
class StatusRead:
    """A good status read (0x72). ``rtt_ms``: the round trip of its last single attempt."""

    status: Any
    rtt_ms: float | None
    at: float


@dataclass(frozen=True)
class AlarmsRead:
    """The active alarms (0x70 / 0x30A slots 1-4), empty slots left out."""

    alarms: tuple[Any, ...]
    at: float


@dataclass(frozen=True)
class PanelRead:
    """What a registered read returned, for the panel that registered it."""

    panel: str
    data: Any
    at: float


@dataclass(frozen=True)
class ReadFailed:
    """A read failed: ``panel`` keeps its old value, shown as stale with ``reason``."""

    panel: str
    reason: str
    at: float


@dataclass(frozen=True)
class LinkChanged:
    """ONLINE / TIMING OUT / OFFLINE (client/link.py)."""

    state: str


@dataclass(frozen=True)
class Detected:
    """Model detection finished (client/detect.py ControllerInfo)."""

    info: Any


@dataclass(frozen=True)
class Problem:
    """Something went wrong for another reason than silence; the loop goes on."""

    text: str


@dataclass(frozen=True)
class Event:
    """A line of the session's log: ``kind`` is "link", "alarm", "write", "control", "file", "app"."""

    time: str
    kind: str
    text: str


Update = StatusRead | AlarmsRead | PanelRead | ReadFailed | LinkChanged | Detected | Problem | Event
