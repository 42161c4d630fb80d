"""Screen 2, Alarms: the active alarms (0x70/0x30A) and the history by category (0x71/0x30B); reset / cancel."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import DataTable, Label, Select

from hses_tui.protocol import AlarmCategory
from hses_tui.session import ALARM_HISTORY

from ..widgets.tables import InfoTable, sync_rows
from .base import Panel

HISTORY_ENTRIES = 20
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
    return f"{data} {form}" if form else str(data)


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
    """The history of one category, as (re)read."""

    history: list[Any]
    category: Any


class Alarms(Panel):
    """Active alarms and the alarm history of one category."""

    SCREEN_ID = "alarms"
    TITLE = "Alarms"
    BINDINGS = [
        ("r", "app.control('reset')", "Alarm reset"),
        ("c", "app.control('cancel')", "Error cancel"),
        Binding("f", "refresh_history", "Re-read history", show=False),
    ]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.category = AlarmCategory.MAJOR
        self._history_wanted = True

    def compose(self) -> ComposeResult:
        yield Label("Active alarms", classes="heading")
        active = InfoTable(id="active")
        self._columns(active)
        yield active
        with Horizontal(classes="bar"):
            yield Label("History", classes="heading")
            yield Select(
                [(CATEGORY_WORDS[c], c) for c in AlarmCategory], value=AlarmCategory.MAJOR, allow_blank=False,
                id="category", compact=True,
            )
        history = DataTable(id="history", cursor_type="row")
        self._columns(history)
        yield history

    def _name_fits(self, table: DataTable) -> int:
        """The Name column's width: what the terminal leaves (less a vertical scrollbar and one
        cell of padding each side of every column), at most the 32 bytes a name has."""
        history = table.id == "history"
        room = (table.size.width or self.app.size.width) - 2
        fixed = sum(WIDTHS.values()) + (3 if history else 0) + 2 * (6 if history else 5)
        return max(12, min(NAME_BYTES, room - fixed))

    def _columns(self, table: DataTable) -> None:
        """(Re)make the columns for the terminal's width."""
        history = table.id == "history"
        width = self._name_fits(table)
        table.clear(columns=True)
        if history:
            table.add_column("#", key="entry", width=3)
        table.add_column("Code", key="code", width=WIDTHS["code"])
        table.add_column("Sub", key="sub", width=WIDTHS["sub"])
        table.add_column("Type", key="type", width=WIDTHS["type"])
        table.add_column("Time", key="time", width=WIDTHS["time"])
        table.add_column("Name", key="name", width=width)
        table._hses_name_width = width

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
    PARTS = {"alarms": "#active", ALARM_HISTORY: "#history"}

    def reads(self) -> dict[str, Any]:
        return {ALARM_HISTORY: self.read}

    async def read(self, client: Any) -> AlarmData | None:
        # The active alarms come with the essentials (poller); only the history is read here.
        history = None
        category = self.category
        if self._history_wanted:
            info = getattr(self.app, "info", None)
            detail = info is not None and info.supports("alarm_detail")  # sub-code strings (0x30B)
            history = await client.read_alarm_history(category, HISTORY_ENTRIES, detail=detail)
            self._history_wanted = False
        if history is None:
            return None
        return AlarmData(list(history), category)

    def show_active(self, alarms: list[Any]) -> None:
        rows = [(f"a{i}", alarm_row(a)) for i, a in enumerate(x for x in alarms if not x.empty)]
        if not rows:
            rows = [("none", (Text(""), Text(""), Text(""), Text(""), Text("no active alarm", style="dim")))]
        self._show_rows(self.query_one("#active", DataTable), rows)

    def show(self, data: AlarmData | None) -> None:
        if data is not None and data.category == self.category:
            entries = [(i, a) for i, a in enumerate(data.history, start=1) if not a.empty]
            rows = [(f"h{i}", (Text(str(i)), *alarm_row(a))) for i, a in entries]
            if not rows:
                rows = [("none", (Text(""), Text(""), Text(""), Text(""), Text(""),
                                  Text(f"no {CATEGORY_WORDS[data.category]} alarms in the history", style="dim")))]
            self._show_rows(self.query_one("#history", DataTable), rows)

    def _show_rows(self, table: DataTable, rows: list[Any]) -> None:
        if getattr(table, "_hses_name_width", 0) != self._name_fits(table):
            self._columns(table)
        table._hses_rows = rows
        sync_rows(table, rows)
