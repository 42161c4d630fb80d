"""Screen 0, Fleet: one line per controller, alarms and offline ones first, filterable; Enter
opens that controller's screens (tui/fleet.py switches the app's session).

A line is right and fresh, or says it is not (hses_tui/fleet/overview.py): a silent controller's
line keeps its last values dimmed, and its link cell says OFFLINE with the age in words (the dim
is only a second signal). Only what changed is repainted (sync_rows): over SSH, a fleet of
controllers that do nothing costs nothing.
"""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.coordinate import Coordinate
from textual.message import Message
from textual.widgets import DataTable, Static

from hses_tui.fleet import ALARM, COLUMNS, LATE, OFFLINE, OverviewRow, in_order, matches, summary

from ..widgets.steady_input import SteadyInput
from ..widgets.tables import set_text, sync_rows

#: Fixed widths (a longer value wraps inside its row: nothing is cut off); the newest alarm
#: takes what the terminal leaves, at least ALARM_MIN, at most a code, a 32-byte name and "(+3)".
WIDTHS = {"Controller": 16, "Link": 14, "Mode": 11, "State": 7, "Servo": 5, "Job": 12, "Line": 4, "Speed": 5}
ALARM_MIN, ALARM_MAX = 16, 42
#: Below WIDE columns the newest alarm comes right after the link, in narrower columns, so that
#: an 80-column terminal shows why a line is on top; of mode, state, servo and speed, those that
#: fit follow (the others are on the controller's own screens). Nothing scrolls sideways: a
#: horizontal scrollbar showed as a stray "▍" under the table, and hid columns without a word.
WIDE = 110
NARROW = ("Controller", "Job", "Line", "Link", "Newest alarm", "Mode", "State", "Servo", "Speed")
NARROW_WIDTHS = {**WIDTHS, "Controller": 12, "Job": 10, "Link": 12}


class FleetTable(DataTable):
    """The overview's table: a row cursor; Enter opens the highlighted controller."""

    BINDINGS = [Binding("enter", "select_cursor", "Open", show=True)]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(cursor_type="row", zebra_stripes=False, **kwargs)
        self.chosen = False  # the operator moved the cursor: it follows that controller

    def on_key(self) -> None:
        self.chosen = True

    def update_cell(self, row_key: Any, column_key: Any, value: Any, *, update_width: bool = False) -> None:
        # DataTable.update_cell repaints the whole table; a line number that moved on is one cell.
        # Repainting just that cell keeps a fleet of busy cells to a few hundred bytes a second
        # over SSH instead of the whole screen every round (bench 11).
        if update_width:
            super().update_cell(row_key, column_key, value, update_width=True)
            return
        self._cell_only = True
        try:
            super().update_cell(row_key, column_key, value)
        finally:
            self._cell_only = False
        self.refresh_coordinate(Coordinate(self.get_row_index(row_key), self.get_column_index(column_key)))

    def refresh(self, *regions: Any, **kwargs: Any) -> Any:
        if getattr(self, "_cell_only", False) and not regions:
            return self  # update_cell's whole-table repaint: the cell is repainted instead
        return super().refresh(*regions, **kwargs)

    def on_click(self) -> None:
        self.chosen = True


class Overview(Vertical):
    """The fleet overview. ``show(rows, armed)`` repaints what changed."""

    BINDINGS = [
        Binding("enter", "open", "Open", show=False),
        Binding("slash", "filter", "Filter", key_display="/"),
    ]
    DEFAULT_CSS = """
    Overview { height: 1fr; padding: 0 1; }
    Overview #fleet-summary { height: 1; text-style: bold; }
    Overview #fleet-armed { height: 1; }
    Overview #fleet-filter { height: 1; border: none; padding: 0 1; margin: 0 0 1 0; width: 60; }
    Overview #fleet-filter:focus { background: $boost; }
    Overview #fleet-table { height: 1fr; max-height: 100%; }
    Overview #fleet-empty { height: auto; color: $text-muted; }
    """

    class Open(Message):
        """The operator asked to open controller ``name``."""

        def __init__(self, name: str) -> None:
            super().__init__()
            self.name = name

    class FilterChanged(Message):
        def __init__(self, text: str) -> None:
            super().__init__()
            self.text = text

    def __init__(self, filter_text: str = "", **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.filter_text = filter_text
        self._rows: list[OverviewRow] = []
        self._armed = ""

    def compose(self) -> ComposeResult:
        yield Static("", id="fleet-summary")
        yield Static("", id="fleet-armed")
        yield SteadyInput(self.filter_text, placeholder="/ filter: a name, a job, ALARM, OFFLINE, TEACH, HOLD ...",
                          id="fleet-filter")
        yield FleetTable(id="fleet-table")
        yield Static("", id="fleet-empty")

    def on_mount(self) -> None:
        self._columns()

    def on_resize(self) -> None:
        if self._layout() != getattr(self.table, "_hses_layout", None):
            self._columns()
            self.show(self._rows, self._armed)

    def _layout(self) -> tuple[tuple[str, ...], dict[str, int]]:
        """The column order and every column's width for the table's width."""
        room = (self.table.size.width or self.app.size.width - 2) - 2  # a vertical scrollbar
        if room + 2 >= WIDE:
            order, widths = COLUMNS, WIDTHS
        else:
            widths = NARROW_WIDTHS
            first = NARROW[:NARROW.index("Newest alarm") + 1]
            order = first
            for column in NARROW[len(first):]:
                wider = order + (column,)
                if sum(widths[c] for c in wider if c != "Newest alarm") + ALARM_MIN + 2 * len(wider) > room:
                    break
                order = wider
        before = sum(widths[c] for c in order if c != "Newest alarm")
        alarm = max(ALARM_MIN, min(ALARM_MAX, room - before - 2 * len(order)))
        return order, {**widths, "Newest alarm": alarm}

    def _columns(self) -> None:
        table = self.table
        layout = self._layout()
        order, widths = layout
        table.clear(columns=True)
        for title in order:
            table.add_column(title, key=title, width=widths[title])
        table._hses_layout = layout  # type: ignore[attr-defined]
        self._order = order

    @property
    def table(self) -> FleetTable:
        return self.query_one("#fleet-table", FleetTable)

    def focus_main(self) -> None:
        self.table.focus()

    # ------------------------------------------------------------------ what it shows
    def show(self, rows: Sequence[OverviewRow], armed: str) -> None:
        """``rows``: every controller's line; ``armed``: who is armed, in words."""
        self._rows = list(rows)
        shown = [r for r in in_order(rows) if matches(r, self.filter_text)]
        head = summary(list(rows))
        if self.filter_text.strip():
            head += f"  ·  {len(shown)} shown (filter {self.filter_text.strip()!r})"
        set_text(self.query_one("#fleet-summary", Static), Text(head))
        self._armed = armed
        set_text(self.query_one("#fleet-armed", Static),
                 Text(armed, style="" if armed.startswith("Nothing") else f"bold {self._colours()['warning']}"))
        table = self.table
        keep = self.highlighted if table.chosen else None
        colours = self._colours()
        order = getattr(self, "_order", COLUMNS)
        sync_rows(table, [(r.name, _cells(r, colours, order)) for r in shown])
        if keep is not None and keep in table.rows:
            index = table.get_row_index(keep)
            if index != table.cursor_row:
                # The highlighted controller stays highlighted when the order changes (an alarm
                # moved it up); at once, after sync_rows' own restore (its old row's index).
                table.move_cursor(row=index, animate=False)
        empty = "" if shown else ("no controller matches the filter" if rows else "no controllers")
        set_text(self.query_one("#fleet-empty", Static), Text(empty))

    def _colours(self) -> dict[str, str]:
        # Rich styles in the cells, so the theme's colours by value (not "$error" variables).
        theme = self.app.current_theme
        fallback = {"success": "green", "warning": "yellow", "error": "red"}
        return {k: getattr(theme, k, None) or v for k, v in fallback.items()}

    @property
    def highlighted(self) -> str | None:
        """The name of the highlighted controller, or None."""
        table = self.table
        if not table.row_count:
            return None
        try:
            key, _ = table.coordinate_to_cell_key(table.cursor_coordinate)
        except Exception:
            return None
        return str(key.value) if key is not None else None

    # ------------------------------------------------------------------ keys
    def highlight(self, name: str) -> None:
        """Put the cursor on ``name`` (back from its screens) and keep it there."""
        table = self.table
        table.chosen = True
        if name in table.rows:
            table.move_cursor(row=table.get_row_index(name), animate=False)

    def action_open(self) -> None:
        name = self.highlighted
        if name is not None:
            self.post_message(self.Open(name))

    def action_filter(self) -> None:
        self.query_one("#fleet-filter", SteadyInput).focus()

    @on(DataTable.RowSelected, "#fleet-table")
    def _selected(self, event: DataTable.RowSelected) -> None:
        event.stop()
        self.post_message(self.Open(str(event.row_key.value)))

    @on(SteadyInput.Changed, "#fleet-filter")
    def _filter_changed(self, event: SteadyInput.Changed) -> None:
        event.stop()
        self.filter_text = event.value
        self.post_message(self.FilterChanged(event.value))
        self.show(self._rows, self._armed)

    @on(SteadyInput.Submitted, "#fleet-filter")
    def _filter_done(self, event: SteadyInput.Submitted) -> None:
        event.stop()
        self.table.focus()

    def clear_filter(self) -> bool:
        """Empty the filter (escape); False when it was empty already."""
        box = self.query_one("#fleet-filter", SteadyInput)
        if not box.value:
            return False
        box.value = ""
        self.table.focus()
        return True


def _cells(row: OverviewRow, c: dict[str, str], order: Sequence[str] = COLUMNS) -> list[Text]:
    """The row's cells in ``order``; a stale row dims (its link cell says why in words)."""
    dim = "dim" if row.stale else ""
    link_style = {OFFLINE: f"bold {c['error']}", LATE: f"bold {c['warning']}"}.get(row.severity, "")
    if row.stale and not link_style:
        link_style = f"bold {c['warning']}"
    if not link_style and row.link.startswith("ONLINE"):
        link_style = c["success"]
    cells = [Text(value, style=dim) for value in row.cells()]
    cells[COLUMNS.index("Link")] = Text(row.link, style=link_style)
    if row.alarm:
        cells[-1] = Text(row.alarm, style=f"bold {c['error']} {dim}".strip() if row.severity == ALARM else dim)
    if row.job_stale:
        cells[1] = Text(cells[1].plain, style="dim")
    if row.armed:
        cells[0] = Text(cells[0].plain, style=f"bold {c['warning']}")
    by_column = dict(zip(COLUMNS, cells))
    return [by_column[column] for column in order]
