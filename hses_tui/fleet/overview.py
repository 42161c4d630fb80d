"""One line per controller of the fleet overview, from its session, in words (no Textual).

Every cell is right and fresh, or says it is not: a controller whose status is stale or whose
link is down keeps its last values, marked (its link cell says OFFLINE / STALE with the age, and
the row is dimmed); a job read that failed says STALE beside the job. The active alarms are only
read while the status says there are some (session/poller.py), so "no alarm" comes from a fresh
status, never from an old list.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

__all__ = ["COLUMNS", "FLEET_JOB", "OverviewRow", "row_of", "in_order", "matches", "summary", "armed_words",
           "ALARM", "OFFLINE", "LATE", "HELD", "FINE"]

#: The columns of ``OverviewRow.cells``.
COLUMNS = ("Controller", "Job", "Line", "Link", "Mode", "State", "Servo", "Speed", "Newest alarm")

#: The overview's own job read on each session (the dashboard reads "job" in its own shape).
FLEET_JOB = "fleet job"

#: Severity ranks: the overview lists the lowest first (alarms and offline controllers on top).
ALARM, OFFLINE, LATE, HELD, FINE = range(5)


@dataclass(frozen=True)
class OverviewRow:
    """The cells of one controller's line; ``stale``: the status-derived cells are not fresh."""

    name: str
    severity: int
    link: str
    mode: str
    state: str
    servo: str
    job: str
    line: str
    speed: str
    alarm: str
    armed: str = ""
    stale: bool = True
    job_stale: bool = False

    def cells(self) -> tuple[str, ...]:
        """In the overview's column order (COLUMNS): what changes every round (the line, the
        round trip) is near the left, since a terminal line is rewritten up to the last cell
        that changed (bench 11)."""
        name = f"{self.name} [{self.armed}]" if self.armed else self.name
        return (name, self.job, self.line, self.link, self.mode, self.state, self.servo, self.speed,
                self.alarm)

    @property
    def words(self) -> str:
        """What the filter looks in (upper case): every cell."""
        return " ".join(self.cells()).upper()


def _age(seconds: float | None) -> str:
    if seconds is None:
        return ""
    return f" {seconds:.0f} s" if seconds < 120 else f" {seconds / 60:.0f} min"


def armed_words(session: Any) -> str:
    actions = getattr(session, "actions", None)
    if actions is None:
        return ""
    kinds = [k.upper() for k in ("writes", "control") if actions.armed(k)]
    return "+".join(kinds)


def row_of(name: str, session: Any, problem: str = "", rtt_ms: float | None = None) -> OverviewRow:
    """``problem``: why the controller could not even be opened (a bad host name), or "";
    ``rtt_ms``: the round trip to show (default: the session's last one)."""
    status = session.status
    link = session.link
    status_age = session.age("status")
    stale = session.stale("status") or link == "OFFLINE"
    armed = armed_words(session)
    if problem:
        return OverviewRow(name, OFFLINE, "NOT OPENED", "?", "?", "?", "", "", "", problem, armed)
    if link == "ONLINE" and not stale:
        rtt = session.rtt_ms if rtt_ms is None else rtt_ms
        link_cell = f"ONLINE {rtt:.0f} ms" if rtt is not None else "ONLINE"
    elif status is None:
        link_cell = link if link != "ONLINE" else "NOT READ YET"  # and "?" in every cell
    else:
        # The age of the status shown: how old everything on this line is.
        link_cell = f"{link}{_age(status_age)}" if link != "ONLINE" else f"STALE{_age(status_age)}"
    if status is None:
        mode = state = servo = "?"
        alarm_cell, severity = "", OFFLINE if link != "ONLINE" else LATE
    else:
        mode = status.mode.value + (" REMOTE" if status.command_remote else "")
        if status.hold_sources:
            state = "HOLD"
        else:
            state = "RUNNING" if status.running else "STOPPED"
        servo = "ON" if status.servo_on else "OFF"
        alarm_cell = _alarm_cell(session, status)
        if link == "OFFLINE":
            severity = OFFLINE  # what it showed last is kept, dimmed; silence is the news
        elif status.alarm or status.error:
            severity = ALARM
        elif stale or link != "ONLINE":
            severity = LATE
        elif status.hold_sources or not status.servo_on:
            severity = HELD
        else:
            severity = FINE
    job_cell = line = speed = ""
    reading = session.reading(FLEET_JOB)
    job_stale = False
    job = reading.value
    if job is not None:
        job_cell, line = str(job.name), str(job.line)
        speed = f"{job.speed_override_percent:.0f} %"
        job_stale = bool(reading.problem) or session.stale(FLEET_JOB)
        if job_stale and not stale:
            job_cell += " (STALE)"
    return OverviewRow(name, severity, link_cell, mode, state, servo, job_cell, line, speed, alarm_cell,
                       armed, stale, job_stale)


def _alarm_cell(session: Any, status: Any) -> str:
    if not (status.alarm or status.error):
        return ""
    alarms = list(session.alarms)
    if alarms and not session.stale("alarms"):
        # The newest: alarm times are "YYYY/MM/DD HH:MM" (PROTOCOL.md §5.1), sortable as text.
        newest = max(alarms, key=lambda a: str(a.time))
        more = f" (+{len(alarms) - 1})" if len(alarms) > 1 else ""
        return f"{newest.code:04d} {newest.name}{more}"
    if status.alarm:  # the list's last read failed or is old: not "never read" when it was
        return "ALARM (list not read yet)" if session.reading("alarms").at is None else "ALARM (list STALE)"
    return "ERROR"


def in_order(rows: Iterable[OverviewRow]) -> list[OverviewRow]:
    """Alarms first, then offline, late, held, the rest; by name within each."""
    return sorted(rows, key=lambda r: (r.severity, r.name))


def matches(row: OverviewRow, text: str) -> bool:
    """Every word of ``text`` appears somewhere in the row (case does not matter)."""
    words = row.words
    return all(word in words for word in text.upper().split())


def summary(rows: list[OverviewRow]) -> str:
    """The overview's header: "8 controllers: 1 in alarm, 1 offline, 6 online"."""
    alarm = sum(r.severity == ALARM for r in rows)
    offline = sum(r.severity == OFFLINE for r in rows)
    late = sum(r.severity == LATE for r in rows)
    parts = [f"{alarm} in alarm"] if alarm else []
    parts += [f"{offline} offline"] if offline else []
    parts += [f"{late} late or stale"] if late else []
    parts.append(f"{len(rows) - alarm - offline - late} fine")
    return f"{len(rows)} controller{'s' if len(rows) != 1 else ''}: {', '.join(parts)}"
