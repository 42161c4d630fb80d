"""A recording as rows of named columns: for ``replay --csv``, ``watch`` and the replay cursor.

Columns are named the operator's way: status bits as the CLI's ``status`` names them
(``running``, ``servo_on``, ``alarm``...), ``job`` ``line`` ``job_step`` ``speed``, ``alarms``,
``pulse.S`` / ``cartesian.X`` / ``torque.S`` per axis, and each watched variable by its address.
A column that was not known in a round (no answer, refused) is an empty cell, never the last
value; the ``note`` column says why.
"""

from __future__ import annotations

import csv
import datetime as _dt
import re
from typing import IO, Any, Iterable, Sequence

from hses_tui import protocol as P

from .codec import status_in, value_shown
from .reader import Recording

STATUS_BITS = tuple(P.Status(0, 0).bits())
PULSE_AXES = ("S", "L", "U", "R", "B", "T", "E", "W")
CART_AXES = ("X", "Y", "Z", "Rx", "Ry", "Rz")
GROUPS: dict[str, tuple[str, ...]] = {
    "status": STATUS_BITS,
    "job": ("job", "line", "job_step", "speed"),  # "step" is the STEP cycle bit
    "pulse": tuple(f"pulse.{a}" for a in PULSE_AXES),
    "cartesian": tuple(f"cartesian.{a}" for a in CART_AXES),
    "torque": tuple(f"torque.{a}" for a in PULSE_AXES),
}


def columns_of(recording: Recording, wanted: Sequence[str] = ()) -> list[str]:
    """The columns to export: all of them, or those named (a group name gives its columns)."""
    watched = [w.get("address", "") for w in recording.header.get("watch", [])]
    every = ["link", "rtt_ms", *STATUS_BITS, *GROUPS["job"], "alarms", *GROUPS["pulse"],
             *GROUPS["cartesian"], *GROUPS["torque"], *watched]
    if not wanted:
        return every
    out: list[str] = []
    lower = {c.lower(): c for c in every}
    for name in wanted:
        key = name.strip()
        if key.lower() in GROUPS:
            out += GROUPS[key.lower()]
        elif key.lower() == "values":
            out += watched
        elif key.lower() in lower:
            out.append(lower[key.lower()])
        else:
            raise ValueError(f"{name!r} is not a recorded column; use a group (status, job, "
                             "pulse, cartesian, torque, values) or a column of the CSV header "
                             f"({', '.join(every[:6])}, ..., line, alarms, pulse.S, torque.S"
                             f"{', ' + watched[0] if watched else ''})")
    return list(dict.fromkeys(out))


def cell(state: dict[str, Any], column: str) -> Any:
    """The value of one column in a state (None when not known)."""
    if column in ("link", "rtt_ms"):
        return state.get(column)
    if column in STATUS_BITS:
        status = status_in(state.get("status"))
        return None if status is None else int(getattr(status, column))
    job = state.get("job")
    if column in GROUPS["job"]:
        if job is None:
            return None
        if column == "job":
            return job["name"]
        return job["speed"] / 100 if column == "speed" else job["line" if column == "line" else "step"]
    if column == "alarms":
        alarms = state.get("alarms")
        if alarms is None:
            return None
        return "; ".join(f"{a['code']:04d} {a['name']}" for a in alarms)
    group, _, axis = column.partition(".")
    if group in ("pulse", "cartesian", "torque") and axis:
        words = state.get(group)
        if words is None:
            return None
        if group == "torque":
            return words[PULSE_AXES.index(axis)]
        axes = PULSE_AXES if group == "pulse" else CART_AXES
        raw = words[5 + axes.index(axis)]
        if group == "pulse":
            return raw
        return raw / 1000 if axes.index(axis) < 3 else raw / 10000  # mm, deg (§4.3)
    values = state.get("values")
    return None if not isinstance(values, dict) else values.get(column)


def clock_text(t: float) -> str:
    return _dt.datetime.fromtimestamp(t).isoformat(timespec="milliseconds")


_OFFSET = re.compile(r"^\+(\d+(?:\.\d*)?)([smh]?)$")
_CLOCK = re.compile(r"^(\d{1,2}):(\d{2})(?::(\d{2}(?:\.\d*)?))?$")


def parse_time(text: str, start: float, stop: float | None = None) -> float:
    """A time in a recording: ``03:12`` / ``03:12:05`` (local clock time, the first such moment
    at or after the start), ``2026-12-14T03:12:05`` (ISO), or ``+90`` / ``+5m`` from the start."""
    text = text.strip()
    match = _OFFSET.match(text)
    if match:
        return start + float(match.group(1)) * {"": 1, "s": 1, "m": 60, "h": 3600}[match.group(2)]
    match = _CLOCK.match(text)
    if match:
        hours, minutes, seconds = int(match.group(1)), int(match.group(2)), float(match.group(3) or 0)
        if hours > 23 or minutes > 59 or seconds >= 60:
            raise ValueError(f"{text!r} is not a clock time (HH:MM or HH:MM:SS)")
        day = _dt.datetime.fromtimestamp(start).replace(hour=hours, minute=minutes, second=0, microsecond=0)
        moment = day.timestamp() + seconds
        first_second = int(start) if match.group(3) else int(start) - int(start) % 60
        while moment < first_second:  # the clock time comes the next day
            day += _dt.timedelta(days=1)
            moment = day.timestamp() + seconds
        return moment
    try:
        return _dt.datetime.fromisoformat(text).timestamp()
    except ValueError:
        raise ValueError(f"{text!r} is not a time: use HH:MM[:SS], an ISO date-time or +SECONDS "
                         "from the start") from None


def rows(recording: Recording, columns: Sequence[str], t_from: float | None = None,
         t_to: float | None = None) -> Iterable[list[str]]:
    """One row per recorded round (a change or a snapshot) between the two times; the first row
    is the state in effect at ``t_from`` (with the time it was recorded)."""
    if not recording.rounds:
        return
    first = recording.index_at(t_from) if t_from is not None else 0
    silent = recording.silent_after
    previous: float | None = None
    for r, state in recording.states(first):
        if t_to is not None and r.t > t_to:
            return
        if previous is not None and r.t - previous > silent:  # the recorder was not running
            yield [clock_text(previous + silent), *("" for _ in columns), "nothing recorded"]
        previous = r.t
        note = "no answer" if state.get("lost") else ""
        yield [clock_text(r.t), *(value_shown(cell(state, c)) for c in columns), note]


def write_csv(out: IO[str], recording: Recording, columns: Sequence[str],
              t_from: float | None = None, t_to: float | None = None) -> int:
    """The header row and a row per round; returns the number of rows."""
    writer = csv.writer(out, lineterminator="\n")
    names = {w.get("address"): w.get("name") for w in recording.header.get("watch", []) if w.get("name")}
    writer.writerow(["time", *(f"{c} {names[c]}" if c in names else c for c in columns), "note"])
    count = 0
    for row in rows(recording, columns, t_from, t_to):
        writer.writerow(row)
        count += 1
    return count


__all__ = ["GROUPS", "STATUS_BITS", "PULSE_AXES", "CART_AXES", "cell", "clock_text",
           "columns_of", "parse_time", "rows", "write_csv"]
