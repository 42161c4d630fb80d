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


def sub_code(alarm: Any) -> str:
    """The sub code as the pendant shows it for the alarm type (PROTOCOL.md §4.5)."""
    data, kind = alarm.data, alarm.type
    if alarm.sub_code_info is not None and str(alarm.sub_code_info):
        return str(alarm.sub_code_info)
    if kind == 0:
        return ""
    if kind == 2:
        return f"[{data & 0xFF:08b}]"
    if kind == 10:
        return f"[{data & 0xFFFF:016b}]"
    if kind == 3:
        return "[" + "".join(a for i, a in enumerate(AXES) if data >> i & 1) + "]"
    if kind == 9:
        return f"[{data - 0x10000 if data & 0x8000 else data}]"
    return f"[{data}]"


def alarm_row(alarm: Any) -> tuple[Any, ...]:
    return (
        Text(f"{alarm.code:04d}", style="bold"),
        Text(sub_code(alarm)),
        Text(str(alarm.type)),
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
                [(c.label, c) for c in AlarmCategory], value=AlarmCategory.MAJOR, allow_blank=False,
                id="category", compact=True,
            )
        history = DataTable(id="history", cursor_type="row")
        history.add_column("#", key="entry", width=3)
        self._columns(history)
        yield history

    @staticmethod
    def _columns(table: DataTable) -> None:
        table.add_column("Code", key="code", width=4)
        table.add_column("Sub", key="sub", width=10)
        table.add_column("Type", key="type", width=4)
        table.add_column("Time", key="time", width=16)
        table.add_column("Name", key="name")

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
        sync_rows(self.query_one("#active", DataTable), rows)

    def show(self, data: AlarmData | None) -> None:
        if data is not None and data.category == self.category:
            entries = [(i, a) for i, a in enumerate(data.history, start=1) if not a.empty]
            rows = [(f"h{i}", (Text(str(i)), *alarm_row(a))) for i, a in entries]
            if not rows:
                rows = [("none", (Text(""), Text(""), Text(""), Text(""), Text(""),
                                  Text(f"no {data.category.label} alarms in the history", style="dim")))]
            sync_rows(self.query_one("#history", DataTable), rows)
