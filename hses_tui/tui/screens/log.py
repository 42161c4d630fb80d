"""Screen 7, Log: connection changes, alarms raised and cleared, and every write (this session)."""

from __future__ import annotations

from dataclasses import dataclass
from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.widgets import Label, RichLog

from ..widgets.safe_text import safe
from .base import Panel

MAX_LINES = 2000


@dataclass(frozen=True)
class LogEntry:
    """One line of the Log screen."""

    time: str
    kind: str  # "link", "alarm", "write", "control", "file", "app"
    text: str


class Events(RichLog):
    """The log's lines; tells the screen when its width may have changed (see EventLog._rewrap)."""

    def on_resize(self) -> None:
        self.call_after_refresh(self._rewrap_panel)

    def _rewrap_panel(self) -> None:
        panel = next((a for a in self.ancestors if isinstance(a, EventLog)), None)
        if panel is not None:
            panel._rewrap()


class EventLog(Panel):
    """The session's events, newest at the bottom; the audit file keeps the writes for good."""

    SCREEN_ID = "log"
    TITLE = "Log"
    POLLED = False

    def compose(self) -> ComposeResult:
        yield Label("", id="log-info")
        # min_width=1: an entry is drawn as wide as the log is, never RichLog's default 78 (at 80
        # columns that is wider than the log: a horizontal scrollbar for two cells).
        yield Events(id="events", max_lines=MAX_LINES, markup=False, highlight=False, wrap=True, min_width=1)

    def focus_main(self) -> None:
        self.query_one("#events", RichLog).focus()

    _filled = False

    def on_mount(self) -> None:
        self.query_one("#log-info", Label).update(Text(f"Audit trail of writes: {self.hses.audit.path}"))

    def activated(self) -> None:
        # A RichLog that has never been shown has no size and queues every write without limit
        # (max_lines applies only once it is drawn): until the Log screen is first opened, the
        # entries live only in app.events (capped), and are written here in one go.
        if not self._filled:
            self._filled = True
            for entry in self.hses.events[-MAX_LINES:]:
                self._write(entry)
        elif not self._wrapped_at:  # entries came while hidden: all drawn again once laid out
            self.call_after_refresh(self._rewrap)

    def add(self, entry: LogEntry) -> None:
        if not self._filled:
            return
        if not self.query_one("#events", RichLog).scrollable_content_region.width:
            # Hidden (another screen shown): no width to draw at; drawn at 0 columns the entry
            # was its kind alone ("FILE", no time, no text). Drawn again when shown (_rewrap).
            self._wrapped_at = 0
            return
        self._write(entry)

    _wrapped_at = 0  # the width the shown entries were wrapped at

    def _rewrap(self) -> None:
        """A RichLog keeps each entry as drawn: wrapped at 80 columns, it stayed so at 200. The
        entries are drawn again for the new width (a resize is rare; at most MAX_LINES)."""
        events = self.query_one("#events", RichLog)
        width = events.scrollable_content_region.width
        if not self._filled or not width or width == self._wrapped_at:
            return
        self._wrapped_at = width
        events.clear()
        for entry in self.hses.events[-MAX_LINES:]:
            self._write(entry)

    def _write(self, entry: LogEntry) -> None:
        theme = self.app.current_theme
        colour = {"alarm": theme.error, "write": theme.warning, "control": theme.warning,
                  "link": theme.accent}.get(entry.kind) or ""
        # A grid, so a long entry wraps under its own text (a hanging indent), not under the time;
        # a word longer than the room (a path) is folded, never cut off.
        line = Table.grid(padding=(0, 1))
        line.add_column(no_wrap=True)
        line.add_column(no_wrap=True, min_width=7)
        line.add_column(overflow="fold")
        line.add_row(Text(entry.time, style="dim"), Text(entry.kind.upper(), style=f"bold {colour}".strip()),
                     safe(Text(entry.text)))  # literal: may quote controller text
        events = self.query_one("#events", RichLog)
        # The log's own width: RichLog measures against the app console's, which a resize may
        # not have changed yet (the entries stayed wrapped at the old width).
        events.write(line, width=events.scrollable_content_region.width or None)
