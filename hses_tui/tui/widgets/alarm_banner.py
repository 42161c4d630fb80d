"""The active alarms and errors, first thing under the status bar on the Dashboard (issue 11 §1).

Each alarm on its own line as the CLI prints it (code, sub-code, name, time), and under it what to
check where hses_tui/context knows a remedy for the code (the controller sends none: users.md P9).
While the status says ALARM or ERROR but no alarm was read yet, it says that in words instead of
showing nothing.
"""

from __future__ import annotations

import calendar
import time
from typing import Any, Sequence

from rich.text import Text
from textual.widgets import Static

from hses_tui.context import remedy_for

from .tables import set_text


def _stamp(alarm: Any) -> float:
    try:
        return calendar.timegm(time.strptime(str(alarm.time).strip(), "%Y/%m/%d %H:%M"))
    except (ValueError, OverflowError):
        return float("-inf")


def newest(alarms: Sequence[Any]) -> Any:
    """The newest active alarm by its own time (slot 1 first when the times are equal:
    the controller puts the newest in slot 1, PROTOCOL.md §5.1); None when there is none."""
    present = [a for a in alarms if not getattr(a, "empty", False)]
    if not present:
        return None
    return max(enumerate(present), key=lambda item: (_stamp(item[1]), -item[0]))[1]


def headline(alarm: Any) -> str:
    """``1377 ENCODER DISCONNECTION``: what the status bar shows of the newest alarm."""
    return f"{alarm.code} {alarm.name}"


def alarm_line(alarm: Any, sub: str, bad: str = "red") -> Text:
    line = Text()
    line.append(" ALARM ", style=f"bold reverse {bad}")
    line.append(f" {alarm.code}", style="bold")
    line.append(f"  sub {sub}  ")
    line.append(str(alarm.name), style="bold")  # controller text, already shown (protocol/text.py)
    line.append(f"  {alarm.time}", style="dim")
    return line


class AlarmBanner(Static):
    """``show(alarms, status)``: the active alarms (empty slots left out) and the status bits."""

    DEFAULT_CSS = """
    AlarmBanner { height: auto; max-height: 12; }
    AlarmBanner.-quiet { color: $text-muted; }
    """

    #: Below 30 rows (80x24), with more than one alarm: a line an alarm, and what to check only for
    #: the newest, cut to one line, so that the positions stay on screen with four alarms active
    #: (issue 11 §6). One alarm keeps what to check in full (three rows at most).
    compact = False

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("", **kwargs)
        self._shown: tuple = ()

    def show(self, alarms: Sequence[Any], status: Any, sub_code: Any = str) -> None:
        """``sub_code(alarm)``: the sub-code as the Alarms screen writes it (its ``sub_code``)."""
        present = [a for a in alarms if not getattr(a, "empty", False)]
        flags = (bool(getattr(status, "alarm", False)), bool(getattr(status, "error", False)))
        key = (tuple((a.code, a.data, str(a.time), str(a.name)) for a in present), flags, self.compact,
               status is None)
        if key == self._shown:
            return  # unchanged: no repaint, no bytes over SSH
        self._shown = key
        bad = getattr(self.app.current_theme, "error", None) or "red"
        compact = self.compact and len(present) > 1
        text = Text(no_wrap=compact, overflow="ellipsis")
        checked = False
        for alarm in present:
            if text:
                text.append("\n")
            text.append_text(alarm_line(alarm, sub_code(alarm), bad))
            remedy = remedy_for(alarm.code)
            if remedy is not None and not (compact and checked):
                checked = True
                text.append(f"\n   check{f' {alarm.code}' if compact else ''}: {remedy.check}")
        if not present and any(flags):
            what = " and ".join(w for w, on in zip(("ALARM", "ERROR"), flags) if on)
            text.append(f" {what} ", style=f"bold reverse {bad}")
            text.append(" on: the alarm list is being read (the Alarms screen, 2, has the history)")
        quiet = not text
        if quiet:  # before the first status read nothing says there is none
            text.append("No active alarm or error" if status is not None else "Alarm state not read yet")
        self.set_class(quiet, "-quiet")
        set_text(self, text)
