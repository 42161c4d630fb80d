"""Screen 2, Alarms: the active alarms (0x70/0x30A) and the history (0x71/0x30B), every category merged
newest first or one category, filterable, exportable to CSV (``x``); reset / cancel."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import DataTable, Input, Label, Select

from hses_tui.context import HistoryEntry, merge_history
from hses_tui.protocol import AlarmCategory
from hses_tui.session import ALARM_HISTORY

from ..widgets.steady_input import SteadyInput
from ..widgets.tables import InfoTable, sync_rows
from .base import Panel

HISTORY_ENTRIES = 20
#: Entries read of each category for the merged history (5 categories: 50 reads on a refresh).
MERGED_ENTRIES = 10
#: The history's first choice: every category, newest first (context/alarms.py merge_history).
ALL = "all"
CATEGORY_WIDTH = 13  # "user (system)"
NONE_ACTIVE, NOT_READ = "no active alarm", "active alarms not read yet"
TYPE_FROM = 100  # columns from which the history has a Type column
AXES = "SLURBTEW"
#: The history categories of 0x71 as the pendant names them.
CATEGORY_WORDS = {AlarmCategory.MAJOR: "major", AlarmCategory.MINOR: "minor",
                  AlarmCategory.USER_SYSTEM: "user (system)", AlarmCategory.USER: "user (user)",
                  AlarmCategory.OFFLINE: "off-line"}
#: What the alarm type says the sub code is (PROTOCOL.md §4.5), in words.
TYPE_WORDS = {0: "none", 1: "number", 2: "bits", 3: "axes", 4: "XYZ", 5: "position", 6: "conveyor",
              8: "groups", 9: "number", 10: "bits", 11: "robot", 12: "groups", 20: "low/high",
              21: "min/max", 22: "min/max", 23: "2 groups", 24: "axis set", 25: "axes+nr",
              27: "group+nr"}
#: Column widths: the code (4 digits), the sub code ("65535 [-1]"; a 16-byte sub-code string
#: wraps), the type in words, the 16-character time. The name takes the rest, up to its 32 bytes,
#: and wraps onto a second line when the terminal is narrower: nothing is cut off.
WIDTHS = {"code": 4, "sub": 12, "type": 8, "time": 16}
NAME_BYTES = 32


def type_words(kind: int) -> str:
    return TYPE_WORDS.get(kind, f"type {kind}")


def sub_code(alarm: Any) -> str:
    """The sub code as the CLI prints it (the alarm data), with the pendant's form for the alarm
    type beside it when that says more (PROTOCOL.md §4.5): "8 [U]", "2 [SV#1]", "65535 [-1]"."""
    data, kind = alarm.data, alarm.type
    if alarm.sub_code_info is not None and str(alarm.sub_code_info):
        form = str(alarm.sub_code_info)
    elif kind == 2:
        form = f"[{data & 0xFF:08b}]"
    elif kind == 10:
        form = f"[{data & 0xFFFF:016b}]"
    elif kind == 3:
        form = "[" + "".join(a for i, a in enumerate(AXES) if data >> i & 1) + "]"
    elif kind == 9 and data & 0x8000:
        form = f"[{data - 0x10000}]"
    else:
        form = ""
    # A sub-code string that only repeats the number ("[1]" beside 1) says nothing more.
    return f"{data} {form}" if form and form.strip("[] ") != str(data) else str(data)


def alarm_row(alarm: Any) -> tuple[Any, ...]:
    return (
        Text(str(alarm.code), style="bold"),  # as the CLI and the pendant: 20, not 0020
        Text(sub_code(alarm)),
        Text(type_words(alarm.type)),
        Text(str(alarm.time)),
        Text(str(alarm.name)),  # literal: a "[bold]" alarm name shows as typed
    )


@dataclass
class AlarmData:
    """The history of one category (or ALL of them merged), as (re)read."""

    history: list[HistoryEntry]
    category: Any


def matches(entry: HistoryEntry, needle: str) -> bool:
    """The filter: the text anywhere in the code, sub-code, name, time or category (any case)."""
    alarm = entry.alarm
    haystack = " ".join((str(alarm.code), sub_code(alarm), str(alarm.name), str(alarm.time),
                         CATEGORY_WORDS[entry.category])).casefold()
    return needle.casefold() in haystack


class Alarms(Panel):
    """Active alarms and the alarm history of one category."""

    SCREEN_ID = "alarms"
    TITLE = "Alarms"
    BINDINGS = [
        # Short words in the footer, so that "? Keys" fits at 80 columns; the help says them whole.
        Binding("r", "app.control('reset')", "Reset", tooltip="Alarm reset (control armed; asks first)"),
        ("c", "app.control('cancel')", "Error cancel"),
        Binding("f", "refresh_history", "Re-read history", show=False),
        Binding("x", "export", "Export", tooltip="Export the history shown to CSV (download folder)"),
        Binding("slash", "filter", "Filter", key_display="/"),
    ]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.category: Any = ALL
        self._history_wanted = True
        self.entries: list[HistoryEntry] = []
        self.history_read = False  # the history is read only while this screen is shown

    def compose(self) -> ComposeResult:
        yield Label("Active alarms", classes="heading")
        active = InfoTable(id="active")
        self._columns(active)
        yield active
        # In the table's place when there is none: a sentence, not a cell under the Name column.
        # Until a read of the alarms is known (show_freshness), "no active alarm" is not said.
        none = Label(Text(NOT_READ, style="dim"), id="active-none")
        none.display = False  # until the alarms are read: before that, nothing is known
        yield none
        with Horizontal(classes="bar"):
            yield Label("History", classes="heading")
            yield Select(
                [("all, newest first", ALL), *((CATEGORY_WORDS[c], c) for c in AlarmCategory)], value=ALL,
                allow_blank=False, id="category", compact=True,
            )
            yield SteadyInput(placeholder="/ filter: code, name...", id="history-filter", compact=True,
                              max_length=32)
        history = DataTable(id="history", cursor_type="row")
        self._columns(history)
        yield history
        none = Label("", id="history-none")  # under the header when nothing is shown, as above
        none.display = False
        yield none

    def _with_type(self, table: DataTable) -> bool:
        """The history shows the Type column from TYPE_FROM columns; narrower, the name gets that
        room (the active alarms above keep it, and the type is in the CSV's sub-code)."""
        return table.id != "history" or (table.size.width or self.app.size.width) >= TYPE_FROM

    def _name_fits(self, table: DataTable) -> int:
        """The Name column's width: what the terminal leaves (less a vertical scrollbar and one
        cell of padding each side of every column), at most the 32 bytes a name has."""
        history = table.id == "history"
        room = (table.size.width or self.app.size.width) - 2
        columns = (6 if history else 5) - (0 if self._with_type(table) else 1)
        fixed = (sum(WIDTHS.values()) - (0 if self._with_type(table) else WIDTHS["type"])
                 + (CATEGORY_WIDTH if history else 0) + 2 * columns)
        return max(12, min(NAME_BYTES, room - fixed))

    def _columns(self, table: DataTable) -> None:
        """(Re)make the columns for the terminal's width."""
        history = table.id == "history"
        width = self._name_fits(table)
        table.clear(columns=True)
        if history:
            table.add_column("Category", key="entry", width=CATEGORY_WIDTH)
        table.add_column("Code", key="code", width=WIDTHS["code"])
        table.add_column("Sub", key="sub", width=WIDTHS["sub"])
        if self._with_type(table):
            table.add_column("Type", key="type", width=WIDTHS["type"])
        table.add_column("Time", key="time", width=WIDTHS["time"])
        table.add_column("Name", key="name", width=width)
        table._hses_layout = (width, self._with_type(table))

    def on_resize(self) -> None:
        for table in self.query(DataTable):
            rows = getattr(table, "_hses_rows", None)
            if rows:
                self._show_rows(table, rows)

    def focus_main(self) -> None:
        self.query_one("#history", DataTable).focus()

    def on_select_changed(self, event: Select.Changed) -> None:
        if event.value is not Select.NULL and event.value != self.category:
            self.category = event.value
            self.action_refresh_history()

    def action_refresh_history(self) -> None:
        self._history_wanted = True
        self.hses.poll_now()

    def activated(self) -> None:
        self._history_wanted = True

    #: The active alarms come with the session's essentials ("alarms"); the history is this
    #: screen's own read. Each dims apart when stale.
    PARTS = {"alarms": "#active, #active-none", ALARM_HISTORY: "#history, #history-none"}

    def reads(self) -> dict[str, Any]:
        return {ALARM_HISTORY: self.read}

    async def read(self, client: Any) -> AlarmData | None:
        # The active alarms come with the essentials (poller); only the history is read here.
        history = None
        category = self.category
        if self._history_wanted:
            info = getattr(self.app, "info", None)
            detail = info is not None and info.supports("alarm_detail")  # sub-code strings (0x30B)
            if category == ALL:
                history = merge_history({c: await client.read_alarm_history(c, MERGED_ENTRIES, detail=detail)
                                         for c in AlarmCategory})
            else:
                alarms = await client.read_alarm_history(category, HISTORY_ENTRIES, detail=detail)
                history = [HistoryEntry(a, category, n) for n, a in enumerate(alarms, 1)]
            self._history_wanted = False
        if history is None:
            return None
        return AlarmData(history, category)

    def show_freshness(self, notes: dict[str, str]) -> None:
        super().show_freshness(notes)
        # An empty list before the first read (the session's start, a screen built late) is no
        # news: "no active alarm" only once the alarms were read, if only long ago (then dimmed).
        words = NOT_READ if notes.get("alarms", "").startswith("NOT READ YET") else NONE_ACTIVE
        if words != self._active_words:
            self._active_words = words
            self.query_one("#active-none", Label).update(Text(words, style="dim"))

    _active_words = NOT_READ

    def show_active(self, alarms: list[Any]) -> None:
        rows = [(f"a{i}", alarm_row(a)) for i, a in enumerate(x for x in alarms if not x.empty)]
        table = self.query_one("#active", DataTable)
        table.display = bool(rows)
        self.query_one("#active-none", Label).display = not rows
        if rows:
            self._show_rows(table, rows)

    def show(self, data: AlarmData | None) -> None:
        if data is not None and data.category == self.category:
            self.entries = [e for e in data.history if not e.alarm.empty]
            self.history_read = True
            self._show_history()

    def shown_entries(self) -> list[HistoryEntry]:
        """The history as the filter leaves it, newest first."""
        needle = self.query_one("#history-filter", Input).value.strip()
        return [e for e in self.entries if matches(e, needle)] if needle else list(self.entries)

    def _show_history(self) -> None:
        rows = [(f"h{e.category.value}-{e.position}", (Text(CATEGORY_WORDS[e.category]), *alarm_row(e.alarm)))
                for e in self.shown_entries()]
        if not rows:
            what = "alarms" if self.category == ALL else f"{CATEGORY_WORDS[self.category]} alarms"
            needle = self.query_one("#history-filter", Input).value.strip()
            words = f"no {what} match {needle!r}" if needle and self.entries else f"no {what} in the history"
            self.query_one("#history-none", Label).update(Text(words, style="dim"))
        table = self.query_one("#history", DataTable)
        self._show_rows(table, rows)
        # The header alone, the sentence right under it. After the rows: an auto height taken
        # while the old rows were still in left the sentence a screen below (seen under load).
        table.set_class(not rows, "-empty")
        if not rows:
            table.refresh(layout=True)
        self.query_one("#history-none", Label).display = not rows

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id == "history-filter":
            self._show_history()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "history-filter":
            self.focus_main()

    def action_filter(self) -> None:
        self.query_one("#history-filter", Input).focus()

    def action_export(self) -> None:
        """x: the history as shown (filtered) into the download folder, as the CLI's CSV."""
        from ..alarm_export import export_history

        entries = self.shown_entries()
        if not entries:
            if not self.history_read:  # from the palette on another screen: waiting would not help
                words = ("Nothing to export yet: the alarm history is read while the Alarms screen is "
                         "shown. Open it (2), then export.")
            elif self.entries:
                words = "Nothing to export: no alarm in the history matches the filter. Clear it (/) first."
            else:
                what = "" if self.category == ALL else f" of {CATEGORY_WORDS[self.category]} alarms"
                words = f"Nothing to export: the controller's alarm history{what} is empty."
            self.app.notify(words, severity="warning")
            return
        try:
            path = export_history(entries, self.hses.download_dir, self.hses.session.name or "controller",
                                  self.hses.clock.now())
        except OSError as error:
            self.app.notify(f"The alarm history was not exported: {error.strerror or error} "
                            f"({self.hses.download_dir}). Check the download folder (--download-dir).",
                            severity="error", markup=False)
            return
        self.app.notify(f"{len(entries)} alarms exported to {path}", markup=False, timeout=6)

    def _show_rows(self, table: DataTable, rows: list[Any]) -> None:
        if getattr(table, "_hses_layout", None) != (self._name_fits(table), self._with_type(table)):
            self._columns(table)
        table._hses_rows = rows
        if not self._with_type(table):  # the history's Type column is left out (see _with_type)
            rows = [(key, (*cells[:3], *cells[4:])) for key, cells in rows]
        sync_rows(table, rows)
