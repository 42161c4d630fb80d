"""Screen 7, Log: connection changes, alarms raised and cleared, and every write (this session)."""

from __future__ import annotations

from dataclasses import dataclass
from rich.text import Text
from textual.app import ComposeResult
from textual.widgets import Label, RichLog

from .base import Panel

MAX_LINES = 2000


@dataclass(frozen=True)
class LogEntry:
    """One line of the Log screen."""

    time: str
    kind: str  # "link", "alarm", "write", "control", "file", "app"
    text: str


class EventLog(Panel):
    """The session's events, newest at the bottom; the audit file keeps the writes for good."""

    SCREEN_ID = "log"
    TITLE = "Log"
    POLLED = False

    def compose(self) -> ComposeResult:
        yield Label("", id="log-info")
        yield RichLog(id="events", max_lines=MAX_LINES, markup=False, highlight=False, wrap=True)

    def focus_main(self) -> None:
        self.query_one("#events", RichLog).focus()

    def on_mount(self) -> None:
        self.query_one("#log-info", Label).update(Text(f"Audit trail of writes: {self.hses.audit.path}"))

    def add(self, entry: LogEntry) -> None:
        theme = self.app.current_theme
        colour = {"alarm": theme.error, "write": theme.warning, "control": theme.warning,
                  "link": theme.accent}.get(entry.kind) or ""
        line = Text(f"{entry.time} ", style="dim")
        line.append(f"{entry.kind.upper():<7} ", style=f"bold {colour}".strip())
        line.append(entry.text)  # literal: may quote controller text
        self.query_one("#events", RichLog).write(line)
