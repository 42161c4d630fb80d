"""Screen 3, I/O: the groups of PROTOCOL.md §8, each byte as 8 signals with their pendant numbers.

``/`` filters by the controller's names (IONAME.DAT, EXIONAME.DAT; issue 11 item 2): only the bytes
with a signal whose name has the text are listed (any area, byte order); the pages, the jump
field and the filter are the Variables screen's too (named_pages.py)."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import DataTable, Input, Label, Select

from hses_tui.protocol import InvalidRequest, VarType, io_areas, io_table_known, remote_select_signal

from ..widgets.steady_input import SteadyInput
from ..widgets.tables import set_text, sync_rows
from .named_pages import PAGE_KEYS, NamedPages, filter_keys
from .page_reads import FoundPage, IOPage, read_bytes

#: Cells of the fixed columns (a signal range, the byte, its hex, 8 bits) with their padding;
#: the Names column (the byte's named signals, bit order) takes what an 80-column terminal
#: leaves, up to NAMES_MOST. The whole name of the signal under the cursor is on the line below.
FIXED = (9 + 2) + (4 + 2) + (3 + 2) + 8 * (2 + 2)
NAMES_LEAST, NAMES_MOST = 12, 40
#: The table's cells around the columns: the screen's padding and a vertical scrollbar.
AROUND = 2 + 2


def parse_io(text: str) -> int | None:
    """The I/O byte of ``#82015`` (a signal: byte = number / 10), ``IO2701`` or ``2701`` (a byte)."""
    text = text.strip().upper()
    try:
        if text.startswith("#"):
            return int(text[1:]) // 10
        if text.startswith("IO"):
            return int(text[2:])
        return int(text)
    except ValueError:
        return None


class IOScreen(NamedPages):
    """One I/O area, a page of bytes at a time; network inputs toggle when writes are armed."""

    SCREEN_ID = "io"
    TITLE = "I/O"
    TABLE_ID, JUMP_ID, FILTER_ID = "io-table", "io-jump", "io-filter"
    NOUN = " bytes"
    BINDINGS = [*PAGE_KEYS, ("t", "toggle", "Toggle input"), *filter_keys("the area's pages")]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model = "yrc1000"
        self.areas = io_areas(self.model)
        self.area = self.areas[0]
        self.start = self.area.first
        self.values: dict[int, int] = {}  # the rows shown: byte -> value (the page, or the finds)
        self._names_width = 0

    def compose(self) -> ComposeResult:
        with Horizontal(classes="bar"):
            yield Select([(a.name, a.name) for a in self.areas], value=self.area.name, allow_blank=False,
                         id="area", compact=True, classes="narrow")
            yield SteadyInput(placeholder=self._example(), id="io-jump", max_length=40, compact=True,
                              classes="narrow")
            yield SteadyInput(placeholder="filter: part of a name", id="io-filter", max_length=40,
                              compact=True, classes="narrow")
            yield Label("", id="io-range")
        yield DataTable(id="io-table", cursor_type="cell")
        yield Label("", id="io-signal")

    def on_mount(self) -> None:
        self._columns()
        self._label()
        info = getattr(self.app, "info", None)  # detected before this screen was first shown
        if info is not None:
            self.on_detected(info)

    def _columns(self) -> None:
        """(Re)make the columns when the Names column's room changed: every column on screen,
        none scrolling sideways (at 80 columns the Names column was cut off)."""
        room = (self.size.width or self.app.size.width) - AROUND - FIXED - 2
        width = max(NAMES_LEAST, min(NAMES_MOST, room))
        if width == self._names_width:
            return
        self._names_width = width
        table = self.query_one("#io-table", DataTable)
        if table.row_count:  # the rows come back: the cursor stays on its byte and column
            self._kept_cell = (self.byte_under_cursor(), table.cursor_column)
        table.clear(columns=True)
        table.add_column("Signals", key="signals", width=9)
        table.add_column("Byte", key="byte", width=4)
        table.add_column("Hex", key="hex", width=3)
        for bit in range(8):
            table.add_column(f" {bit}", key=f"bit{bit}", width=2)
        table.add_column("Names", key="names", width=width)
        if self.values:
            self._show_rows()

    def on_resize(self) -> None:
        self._columns()

    def fit_page(self, page: int) -> None:
        # A jump's byte not yet shown (a refit before the rows came) is where it goes.
        byte = self._cursor_at
        if byte is None or byte not in self.area:
            under = self.byte_under_cursor()
            byte = under if under is not None and under in self.area else self.start
        self.page = page
        # The page holding the byte the cursor is on (or goes to).
        self.start = self.area.first + (byte - self.area.first) // page * page
        self._kept_rows = bool(self.values)
        self._label()
        self.hses.poll_now()

    def _example(self) -> str:
        """A signal and a byte of this model's table (§8: #82015 is byte 8201 on DX100/FS100 only)."""
        network = next(a for a in self.areas if a.writable)
        return f"jump: {remote_select_signal(self.model)} / {network.first}"

    def on_detected(self, info: Any) -> None:
        family = str(getattr(info, "family", "") or "")
        model = family.lower() or "yrc1000"  # "?": the YRC1000 table, marked assumed
        self.model = model
        areas = io_areas(model)
        if areas != self.areas:
            self.areas = areas
            self.area = areas[0]
            self.start = self.area.first
            select = self.query_one("#area", Select)
            select.set_options([(a.name, a.name) for a in areas])
            select.value = self.area.name
        self.query_one("#io-jump", Input).placeholder = self._example()
        self._label()

    def _label(self) -> None:
        if self.filter:
            text = self._filter_note()
        else:
            # The range only: whether the area is writable, and an assumed table, are on the line
            # below the table (on an 80-column bar "writable" was cut off).
            # Named bytes, as the Signals column's pendant numbers are signals (#00010-17 is byte 1);
            # "in" the area's range, not "of" its count ("8201-8220 of 20" reads as a mistake).
            last = min(self.start + self.page - 1, self.area.last)
            text = f"bytes {self.start}-{last} in {self.area.first}-{self.area.last}"
            shown = (min(self.values), max(self.values)) if self._kept_rows and self.values else None
            if shown is not None and shown != (self.start, last):
                # The rows are still the page before (its read not answered yet, or failing):
                # the label says what they are, never the page asked above rows it does not hold.
                text = f"bytes {shown[0]}-{shown[1]} shown, {self.start}-{last} not read yet"
        set_text(self.query_one("#io-range", Label), Text(text, no_wrap=True, overflow="ellipsis"))
        self._show_signal()

    def on_select_changed(self, event: Select.Changed) -> None:
        for area in self.areas:
            if area.name == event.value and area is not self.area:
                self._close_filter()
                self.area = area
                self.start = area.first
                # The area opens on its first page: the cursor on its first byte, in the column
                # it was in (the row number of the area left means nothing here).
                self._cursor_at = area.first
                self._column_to = self.query_one("#io-table", DataTable).cursor_column
                self._kept_rows = bool(self.values)
                self._label()
                self.hses.poll_now()

    def turn_page(self, step: int) -> None:
        start = self.start + step * self.page
        if self.area.first <= start <= self.area.last:
            self.start = start
            self._kept_rows = bool(self.values)
            self._label()
            self.hses.poll_now()

    # ------------------------------------------------------------------ the name filter's parts
    def search(self, text: str) -> list[int]:
        from hses_tui.context import Signal

        return sorted({t.byte for t, _ in self.names.search(text) if isinstance(t, Signal)
                       and self._area_of(t.byte) is not None})

    def _found_changed(self) -> None:
        self._to_pages()

    def _to_pages(self) -> None:
        """What the filter or the area's page lists now, read again."""
        self.values, self._kept_cell = {}, None
        self.query_one("#io-table", DataTable).clear()
        self._kept_rows = False
        self._label()
        self.hses.poll_now()

    def _area_of(self, byte: int) -> Any:
        return next((a for a in self.areas if byte in a), None)

    def on_names(self, names: Any) -> None:
        self.names = names
        if self.filter:
            self._find(self.filter, keep_page=True)  # the new names may find other bytes
        elif self.values:
            self._show_rows()

    # ------------------------------------------------------------------ jump
    def jump_to(self, text: str) -> None:
        from hses_tui.context import Signal

        byte, bit = parse_io(text), None
        if byte is None:
            named = self.first_named(text, Signal, "signals")
            if named is not None:
                byte, bit = named.byte, named.bit
        area = None if byte is None else self._area_of(byte)
        if area is None:
            network = next(a for a in self.areas if a.writable)
            raise InvalidRequest(f"{text!r} is no I/O signal, byte or signal name of this controller "
                                 f"(signals: #00010, #{network.first * 10:05d}; bytes: 1, {network.first}).")
        self._close_filter()
        self._column_to = None if bit is None else 3 + bit
        self.area = area
        self.start = area.first + (byte - area.first) // self.page * self.page
        select = self.query_one("#area", Select)
        with select.prevent(Select.Changed):
            select.value = area.name
        self._cursor_at = byte
        self._kept_rows = bool(self.values)  # the page's rows come with the answer
        if self.values:
            self._show_rows()  # on the page shown already: the cursor goes there now
        self._label()
        self.hses.poll_now()

    #: The byte a jump put the cursor on, until its row is shown for the page asked (None:
    #: nothing pending; the cursor stays on the byte it is on, as drawn, whatever the rows), and
    #: its column: a named signal's bit, else the cursor's (a bit's at least).
    _cursor_at: int | None = None
    _column_to: int | None = None
    #: The rows shown are not the page asked (a jump, a refit, another page: not read yet).
    _kept_rows = False
    #: The byte and column the cursor was on when new columns took the rows away.
    _kept_cell: tuple[int | None, int] | None = None

    # ------------------------------------------------------------------ read and show
    async def read(self, client: Any) -> IOPage | FoundPage:
        if self.filter:
            text, start = self.filter, self.found.start
            shown = self.found.shown(self.page)
            return FoundPage(text, start, shown, await read_bytes(client, shown))
        area, start = self.area, self.start
        count = min(self.page, area.last - start + 1)
        values = list(await client.read_range(VarType.IO, start, count))  # odd tails: see read_range
        return IOPage(area.name, start, values)

    def show(self, data: IOPage | FoundPage) -> None:
        if isinstance(data, FoundPage):
            if data.text != self.filter or data.start != self.found.start:
                return  # an answer for a filter or page the operator has left
            self.values = dict(zip(data.found, data.values))
        elif (self.filter or data.area != self.area.name or data.start != self.start
              or len(data.values) != min(self.page, self.area.last - self.start + 1)):
            return  # an answer for a page the operator has already left (or of the size before a refit)
        else:
            self.values = {data.start + i: v for i, v in enumerate(data.values)}
        relabel, self._kept_rows = self._kept_rows, False
        self._show_rows(answered=True)
        if relabel:
            self._label()  # the rows are the page asked now

    def _names_cell(self, byte: int) -> Text:
        names = self.names.byte_names(byte) if self.names else ()
        text = Text(" · ".join(f"{bit} {n}" for bit, n in enumerate(names) if n), no_wrap=True,
                    overflow="ellipsis")
        if text.cell_len > self._names_width:
            text.truncate(self._names_width, overflow="ellipsis")
        return text

    def _show_rows(self, answered: bool = False) -> None:
        """The rows: ``answered`` when they are the answer for the page or finds now asked (not
        rows kept from before), so a pending cursor is placed for good."""
        rows = []
        for byte, value in self.values.items():
            first = byte * 10
            cells: list[Any] = [Text(f"#{first:05d}-{(first + 7) % 100:02d}"), Text(str(byte)),
                                Text(f"{value:02X}")]
            for bit in range(8):
                on = bool(value >> bit & 1)
                cells.append(Text("●1" if on else "○0", style="bold" if on else "dim"))
            cells.append(self._names_cell(byte))
            rows.append((f"b{byte}", cells))
        table = self.query_one("#io-table", DataTable)
        kept, self._kept_cell = self._kept_cell or (self.byte_under_cursor(), table.cursor_column), None
        sync_rows(table, rows)
        target = self._cursor_at
        placed = target is not None and f"b{target}" in table.rows
        # At once, with the rows: a key handled before the next refresh (t, Enter, w) acts on the
        # signal the cursor is drawn on (it was moved after a refresh: on row 0 meanwhile).
        if placed:
            column = max(table.cursor_column, 3) if self._column_to is None else self._column_to
            table.move_cursor(row=table.get_row_index(f"b{target}"), column=column, animate=False)
        elif kept[0] is not None and f"b{kept[0]}" in table.rows:  # as drawn: the operator's
            table.move_cursor(row=table.get_row_index(f"b{kept[0]}"), column=kept[1], animate=False)
        if answered or (placed and not self._kept_rows):
            self._cursor_at = self._column_to = None  # done (or again on the page asked's own rows)
        self._show_signal()

    def on_data_table_cell_highlighted(self, event: DataTable.CellHighlighted) -> None:
        self._show_signal()

    def _show_signal(self) -> None:
        """The signal under the cursor with its whole name and state, and its area's rule."""
        from hses_tui.context import Signal

        signal = self.selected_signal()
        # A filter lists bytes of any area: without a signal selected, no area is the rule.
        area = self._area_of(signal[0]) if signal else (None if self.filter else self.area)
        text = f"{area.name}, {'writable: t toggles a signal' if area.writable else 'read only'}" if area else ""
        if not io_table_known(self.model):
            text += ", table assumed"  # DX200: no verbatim I/O table (PROTOCOL.md §8)
        if signal is not None:
            byte, bit = signal
            target = Signal(byte * 10 + bit)
            name = self.names.name_of(target) if self.names else None
            state = "ON" if self.values[byte] >> bit & 1 else "OFF"
            text = f"{target} {name or '(no name)'}: {state}  ·  {text}"
        set_text(self.query_one("#io-signal", Label), Text(text, no_wrap=True, overflow="ellipsis"))

    def byte_under_cursor(self) -> int | None:
        """The byte of the row the cursor is on, as drawn (its key: b<byte>)."""
        table = self.query_one("#io-table", DataTable)
        return int(str(table.ordered_rows[table.cursor_row].key.value)[1:]) if table.row_count else None

    def selected_signal(self) -> tuple[int, int] | None:
        """(byte, bit) under the cursor, or None when the cursor is not on a signal."""
        table = self.query_one("#io-table", DataTable)
        if not table.row_count:
            return None
        row, column = table.cursor_coordinate
        bit = column - 3
        if not 0 <= bit <= 7:
            return None
        shown = list(self.values)  # the rows in order: the page, or the filter's finds
        return (shown[row], bit) if row < len(shown) else None

    def watch_target(self) -> Any:
        """w: the signal under the cursor (#20010), or its byte (IO2001) from the first columns."""
        from hses_tui.context import Signal
        from hses_tui.protocol import Address

        signal = self.selected_signal()
        if signal is not None:
            return Signal(signal[0] * 10 + signal[1])
        byte = self.byte_under_cursor()
        return Address(VarType.IO, byte) if byte is not None else None

    def action_toggle(self) -> None:
        signal = self.selected_signal()
        if signal is None:
            self.app.notify("Put the cursor on a signal (columns 0-7) first.", severity="warning")
            return
        byte, bit = signal
        area = self._area_of(byte) or self.area  # a filter lists bytes of any area
        if not area.writable:
            self.app.notify(
                f"#{byte * 10 + bit:05d} is in the {area.name} area: only network inputs can be "
                "written over HSES.", severity="warning", markup=False)
            return
        self.hses.toggle_signal(byte, bit, self.values[byte])

    def on_data_table_cell_selected(self, event: DataTable.CellSelected) -> None:
        signal = self.selected_signal()
        area = self._area_of(signal[0]) if signal else self.area
        if area is not None and area.writable:
            self.action_toggle()
