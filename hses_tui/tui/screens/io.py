"""Screen 3, I/O: the groups of PROTOCOL.md §8, each byte as 8 signals with their pendant numbers.

``/`` filters by the controller's names (IONAME.DAT, EXIONAME.DAT; issue 11 item 2): only the bytes
with a signal whose name has the text are listed (any area, byte order), read as usual; Esc
returns to the area's pages."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import DataTable, Input, Label, Select

from hses_tui.protocol import VarType, io_areas, io_table_known, remote_select_signal

from ..widgets.page_size import page_rows
from ..widgets.steady_input import SteadyInput
from ..widgets.tables import set_text, sync_rows
from .base import Panel

PAGE = 16
#: The Names column: the byte's named signals, bit order (the whole name of the signal under the
#: cursor is on the line below the table).
NAMES_WIDTH = 26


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


@dataclass
class IOPage:
    """Values of one page of I/O bytes."""

    area: str
    start: int
    values: list[int]


@dataclass
class FilteredBytes:
    """A page of the I/O bytes a name filter found, as read."""

    text: str
    start: int
    bytes: list[int]
    values: list[int]


async def read_bytes(client: Any, found: list[int]) -> list[int]:
    """The values of scattered I/O bytes: one plural read per run of consecutive bytes."""
    values: list[int] = []
    i = 0
    while i < len(found):
        j = i + 1
        while j < len(found) and found[j] == found[j - 1] + 1:
            j += 1
        values += list(await client.read_range(VarType.IO, found[i], j - i))
        i = j
    return values


class IOScreen(Panel):
    """One I/O area, a page of bytes at a time; network inputs toggle when writes are armed."""

    SCREEN_ID = "io"
    TITLE = "I/O"
    BINDINGS = [
        Binding("pageup,left_square_bracket", "page(-1)", "Previous page", key_display="PgUp", priority=True,
                show=False),
        Binding("pagedown,right_square_bracket", "page(1)", "Page", key_display="PgUp/PgDn", priority=True),
        ("t", "toggle", "Toggle input"),
        ("g", "jump", "Jump to"),
        Binding("slash", "filter", "Filter by name", key_display="/", show=False),
        Binding("escape", "leave_filter", "Leave the name filter (the area's pages)", key_display="Esc",
                show=False),
        Binding("n", "reload_names", "Reload names", show=False),
    ]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model = "yrc1000"
        self.areas = io_areas(self.model)
        self.area = self.areas[0]
        self.start = self.area.first
        self.values: dict[int, int] = {}
        self.names: Any = None  # hses_tui.context.Names of this controller (tui/context.py)
        self.filter = ""  # the name filter's text; "" = the pages of one area
        self.matches: list[int] = []  # every byte with a signal the filter found
        self.match_start = 0  # the first of them on the page shown

    def compose(self) -> ComposeResult:
        with Horizontal(classes="bar"):
            yield Label("Area", classes="heading")
            yield Select([(a.name, a.name) for a in self.areas], value=self.area.name, allow_blank=False,
                         id="area", compact=True, classes="narrow")
            yield SteadyInput(placeholder=self._example(), id="io-jump", max_length=40, compact=True,
                              classes="narrow")
            # In the jump field's place while filtering (an 80-column bar has no room for both).
            yield SteadyInput(placeholder="filter: part of a name", id="io-filter", max_length=40,
                              compact=True, classes="narrow")
            yield Label("", id="io-range")
        table = DataTable(id="io-table", cursor_type="cell")
        table.add_column("Signals", key="signals", width=13)
        table.add_column("Byte", key="byte", width=6)
        table.add_column("Hex", key="hex", width=4)
        for bit in range(8):
            table.add_column(f" {bit}", key=f"bit{bit}", width=3)
        table.add_column("Names", key="names", width=NAMES_WIDTH)
        yield table
        yield Label("", id="io-signal")

    def on_mount(self) -> None:
        self.query_one("#io-filter", Input).display = False
        self._label()
        info = getattr(self.app, "info", None)  # detected before this screen was first shown
        if info is not None:
            self.on_detected(info)

    def focus_main(self) -> None:
        self.query_one("#io-table", DataTable).focus()

    page = PAGE  # bytes a page reads: as many as the table shows (widgets/page_size.py)

    def on_resize(self) -> None:
        self.call_after_refresh(self._fit_page)

    def _fit_page(self) -> None:
        table = self.query_one("#io-table", DataTable)
        page = page_rows(table)
        if page != self.page and self.filter:
            self.page = page
            self.match_start -= self.match_start % page
            self._find(self.filter, keep_page=True)
        elif page != self.page:
            byte = self.start + (table.cursor_row if table.row_count else 0)
            self.page = page
            self.start = self.area.first + (byte - self.area.first) // page * page
            self._cursor_to = byte - self.start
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
            set_text(self.query_one("#io-range", Label), Text(self._filter_note()))
            return
        last = min(self.start + self.page - 1, self.area.last)
        text = f"{self.start}-{last} of {self.area.first}-{self.area.last}"
        text += " writable" if self.area.writable else " read only"
        if not io_table_known(self.model):
            text += " table assumed"  # DX200: no verbatim I/O table (PROTOCOL.md §8)
        set_text(self.query_one("#io-range", Label), Text(text))

    def on_select_changed(self, event: Select.Changed) -> None:
        for area in self.areas:
            if area.name == event.value and area is not self.area:
                self._close_filter()
                self.area = area
                self.start = area.first
                self._label()
                self.hses.poll_now()

    def action_jump(self) -> None:
        if self.filter or self.query_one("#io-filter", Input).display:
            self.action_leave_filter()  # a jump goes to a page: the filter ends
        self.query_one("#io-jump", Input).focus()

    # ------------------------------------------------------------------ the name filter
    def action_filter(self) -> None:
        self.query_one("#io-jump", Input).display = False
        field = self.query_one("#io-filter", Input)
        field.display = True
        field.focus()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "leave_filter":  # Esc: only while filtering (else it cancels a transfer)
            return bool(self.is_mounted and self.query_one("#io-filter", Input).display)
        return True

    def action_leave_filter(self) -> None:
        self._close_filter()
        self._to_pages()
        self.focus_main()

    def _close_filter(self) -> None:
        field = self.query_one("#io-filter", Input)
        if field.display or self.filter:
            with field.prevent(Input.Changed):
                field.value = ""
            field.display = False
            self.query_one("#io-jump", Input).display = True
        self.filter, self.matches, self.match_start = "", [], 0

    def _to_pages(self) -> None:
        """The area's page shown before the filter, read again."""
        self.values = {}
        self.query_one("#io-table", DataTable).clear()
        self._label()
        self.hses.poll_now()

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id != "io-filter":
            return
        text = event.value.strip()
        if text:
            self._find(text)
        elif self.filter:  # emptied: the pages again, the filter field stays for more typing
            self.filter, self.matches, self.match_start = "", [], 0
            self._to_pages()

    def _find(self, text: str, keep_page: bool = False) -> None:
        """Show the bytes with a signal whose controller name has ``text`` (read as usual)."""
        from hses_tui.context import Signal

        names = self.names
        found = sorted({t.byte for t, _ in names.search(text) if isinstance(t, Signal)
                        and self._area_of(t.byte) is not None}) if names else []
        if not keep_page or text != self.filter:
            self.match_start = 0
        self.filter, self.matches = text, found
        self.match_start = min(self.match_start, max(0, len(found) - 1) // self.page * self.page)
        self.values = {}
        self.query_one("#io-table", DataTable).clear()
        self._label()
        self._show_signal()
        self.hses.poll_now()

    def _filter_note(self) -> str:
        if not self.names:
            return "no names loaded (n reads them)"
        if not self.matches:
            return f"no name has {self.filter!r}"
        last = min(self.match_start + self.page, len(self.matches))
        return f"{self.match_start + 1}-{last} of {len(self.matches)} bytes named *{self.filter}*"

    def _area_of(self, byte: int) -> Any:
        return next((a for a in self.areas if byte in a), None)

    def action_reload_names(self) -> None:
        self.hses.context.reload_names()
        self.app.notify("Reading the controller's names again (IONAME.DAT, EXIONAME.DAT, VARNAME.DAT).",
                        timeout=3)

    def on_names(self, names: Any) -> None:
        self.names = names
        if self.filter:
            self._find(self.filter, keep_page=True)  # the new names may find other bytes
        elif self.values:
            self.show(IOPage(self.area.name, self.start, [self.values[b] for b in sorted(self.values)]))

    def _by_name(self, text: str) -> tuple[int, int] | None:
        """(byte, bit) of the signal named ``text`` (exactly, any case), else of the first whose
        name contains it; None if none."""
        from hses_tui.context import Signal

        names = self.names
        if not names or not text.strip():
            return None
        exact = [t for t in names.find(text) if isinstance(t, Signal)]
        found = exact or [t for t, _ in names.search(text) if isinstance(t, Signal)]
        if not found:
            return None
        if len(found) > 1:
            more = ", ".join(names.label(t) for t in found[1:6])
            self.app.notify(f"{len(found)} signals match {text!r}; showing {names.label(found[0])}. "
                            f"Also: {more}{' ...' if len(found) > 6 else ''}", markup=False, timeout=8)
        return found[0].byte, found[0].bit

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "io-filter":
            if not event.value.strip():
                self.action_leave_filter()
            else:
                self.focus_main()  # the filter stays: move, toggle, watch
            return
        if event.input.id != "io-jump":
            return
        byte = parse_io(event.value)
        bit = None
        if byte is None:
            named = self._by_name(event.value)
            if named is not None:
                byte, bit = named
        area = None if byte is None else next((a for a in self.areas if byte in a), None)
        if area is None:
            network = next(a for a in self.areas if a.writable)
            self.app.notify(f"{event.value!r} is no I/O signal, byte or signal name of this controller "
                            f"(signals: #00010, #{network.first * 10:05d}; bytes: 1, {network.first}).",
                            severity="warning", markup=False)
            # A bad entry does not stay to be corrected by accident (issue 11 item 7).
            event.input.clear()
            self.focus_main()
            return
        event.input.clear()
        self._close_filter()
        self._bit_to = bit
        self.area = area
        self.start = area.first + (byte - area.first) // self.page * self.page
        select = self.query_one("#area", Select)
        with select.prevent(Select.Changed):
            select.value = area.name
        self._cursor_to = byte - self.start
        self._label()
        self.focus_main()
        self.hses.poll_now()

    _cursor_to = 0
    _bit_to: int | None = None

    def _names_cell(self, byte: int) -> Text:
        names = self.names.byte_names(byte) if self.names else ()
        text = Text(" · ".join(f"{bit} {n}" for bit, n in enumerate(names) if n), no_wrap=True,
                    overflow="ellipsis")
        if text.cell_len > NAMES_WIDTH:
            text.truncate(NAMES_WIDTH, overflow="ellipsis")
        return text

    def on_data_table_cell_highlighted(self, event: DataTable.CellHighlighted) -> None:
        self._show_signal()

    def _show_signal(self) -> None:
        """The signal under the cursor with its whole name and state, below the table."""
        from hses_tui.context import Signal

        signal = self.selected_signal()
        label = self.query_one("#io-signal", Label)
        if signal is None:
            set_text(label, Text(""))
            return
        byte, bit = signal
        target = Signal(byte * 10 + bit)
        name = self.names.name_of(target) if self.names else None
        state = "ON" if self.values[byte] >> bit & 1 else "OFF"
        set_text(label, Text(f"{target} {name or '(no name)'}: {state}"))

    def action_page(self, step: int) -> None:
        if self.filter:
            start = self.match_start + step * self.page
            if 0 <= start < len(self.matches):
                self.match_start = start
                self._find(self.filter, keep_page=True)
            return
        start = self.start + step * self.page
        if start > self.area.last or start < self.area.first:
            return
        self.start = start
        self._label()
        self.hses.poll_now()

    async def read(self, client: Any) -> IOPage | FilteredBytes:
        if self.filter:
            text, start = self.filter, self.match_start
            shown = self.matches[start:start + self.page]
            return FilteredBytes(text, start, shown, await read_bytes(client, shown))
        area, start = self.area, self.start
        count = min(self.page, area.last - start + 1)
        values = list(await client.read_range(VarType.IO, start, count))  # odd tails: see read_range
        return IOPage(area.name, start, values)

    def show(self, data: IOPage | FilteredBytes) -> None:
        if isinstance(data, FilteredBytes):
            if data.text != self.filter or data.start != self.match_start:
                return  # an answer for a filter or page the operator has left
            self.values = dict(zip(data.bytes, data.values))
        elif self.filter or data.area != self.area.name or data.start != self.start:
            return  # an answer for a page the operator has already left
        else:
            self.values = {data.start + i: v for i, v in enumerate(data.values)}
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
        reshaped = sync_rows(table, rows)
        if reshaped and self._cursor_to or self._bit_to is not None:
            column = max(table.cursor_column, 3) if self._bit_to is None else 3 + self._bit_to
            # After the rows are laid out (a cursor moved right after add_row is clamped to 0).
            move = table.call_after_refresh if reshaped else (lambda f, **kw: f(**kw))
            move(table.move_cursor, row=self._cursor_to, column=column, animate=False)
            self._cursor_to, self._bit_to = 0, None
        self._show_signal()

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
        table = self.query_one("#io-table", DataTable)
        shown = list(self.values)
        byte = shown[table.cursor_row] if table.row_count and table.cursor_row < len(shown) else None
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
