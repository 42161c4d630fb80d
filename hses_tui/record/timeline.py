"""What happened in a recording, as a list to read and jump from: alarms raised and cleared,
status bits switched, the link lost and back, rounds without an answer."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .export import cell, columns_of
from .reader import Recording

#: Status bits in the pendant's words (the Dashboard's labels).
BIT_WORDS = {"step": "STEP", "one_cycle": "1 CYCLE", "auto_continuous": "AUTO", "running": "RUNNING",
             "speed_limited": "SPEED LIMIT", "teach": "TEACH", "play": "PLAY",
             "command_remote": "REMOTE", "hold_pendant": "HOLD PENDANT",
             "hold_external": "HOLD EXTERN", "hold_command": "HOLD COMMAND", "alarm": "ALARM",
             "error": "ERROR", "servo_on": "SERVO ON"}


@dataclass(frozen=True)
class Event:
    index: int  # the round
    t: float
    kind: str  # "alarm", "status", "link"
    text: str  # controller text inside is the exact decoding: the viewer makes it visible


def _alarm_key(a: dict[str, Any]) -> tuple:
    return a.get("code"), a.get("sub"), a.get("time")


def timeline(recording: Recording) -> list[Event]:
    events: list[Event] = []
    alarms: dict[tuple, dict] = {}
    bits: dict[str, int | None] = {}
    link: str | None = None
    lost = False
    for i, (r, state) in enumerate(recording.states()):
        if state.get("lost") and not lost:
            events.append(Event(i, r.t, "link", "no answer: values not known"))
        lost = bool(state.get("lost"))
        if state.get("link") != link:
            if link is not None:
                events.append(Event(i, r.t, "link", f"link {state.get('link')}"))
            link = state.get("link")
        if lost:
            continue
        now = state.get("alarms")
        if now is not None:
            current = {_alarm_key(a): a for a in now}
            for key, a in current.items():
                if key not in alarms:
                    events.append(Event(i, r.t, "alarm", f"raised {a['code']:04d} {a['name']} (sub {a.get('sub', 0)})"))
            for key, a in alarms.items():
                if key not in current:
                    events.append(Event(i, r.t, "alarm", f"cleared {a['code']:04d} {a['name']}"))
            alarms = current
        for bit, word in BIT_WORDS.items():
            value = cell(state, bit)
            if value is None:
                continue
            if bit in bits and bits[bit] != value:
                events.append(Event(i, r.t, "status", f"{word} {'on' if value else 'off'}"))
            bits[bit] = value
    return events


def next_change(recording: Recording, index: int, column: str, backwards: bool = False) -> int | None:
    """The next (or previous) round after ``index`` where ``column`` differs from its value at
    ``index``; None when it never does. ``column`` is a CSV column name (``line``, ``D010``)."""
    chosen = columns_of(recording, [column])
    if len(chosen) != 1:
        raise ValueError(f"{column!r} names {len(chosen)} columns; choose one, e.g. {chosen[0]}")
    column = chosen[0]
    here = cell(recording.state_at(index), column)
    if backwards:
        for i in range(index - 1, -1, -1):
            if cell(recording.state_at(i), column) != here:
                return i
        return None
    if index + 1 >= len(recording):
        return None
    for i, (_, state) in enumerate(recording.states(index + 1), index + 1):
        if cell(state, column) != here:
            return i
    return None


def next_alarm(recording: Recording, index: int, events: list[Event] | None = None) -> int | None:
    """The next round after ``index`` where an alarm was raised."""
    for event in events if events is not None else timeline(recording):
        if event.kind == "alarm" and event.text.startswith("raised") and event.index > index:
            return event.index
    return None


__all__ = ["BIT_WORDS", "Event", "next_alarm", "next_change", "timeline"]
