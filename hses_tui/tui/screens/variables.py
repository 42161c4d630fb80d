"""Screen 4, Variables: B, I, D, R, S, P, BP, EX and registers M, a page at a time (plural reads).

``/`` filters by the controller's names (VARNAME.DAT, issue 11 item 2): only the variables whose
name has the text are listed (any type, address order), read as usual; Esc returns to the pages."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import DataTable, Input, Label, Select

from hses_tui.protocol import Address, ControllerError, InvalidRequest, VarType, parse_address

from ..widgets.page_size import page_rows
from ..widgets.steady_input import SteadyInput
from ..values import UNDEFINED_POSITION, Unavailable, show_value
from ..widgets.tables import set_text, sync_rows
from .base import Panel

PAGE = 16
TYPES = (VarType.B, VarType.I, VarType.D, VarType.R, VarType.S, VarType.P, VarType.BP, VarType.EX, VarType.M)
ADDRESS_WIDTH = 7
#: The widest value each scalar type can hold, as shown (PROTOCOL.md §4.6): the Value column is
#: that wide from the start, so a value that grows (I000 5 -> -32768) is never cut off.
EXTREMES = {VarType.B: (255,), VarType.I: (-32768,), VarType.D: (-2**31,), VarType.M: (65535,),
            VarType.R: (-3.4028235e38, -1.1754944e-38, float("-inf"), float("nan"))}
#: Cells around the Value column: the Address column and both columns' padding, and a vertical
#: scrollbar (when a page of wrapped positions is taller than the screen).
AROUND = ADDRESS_WIDTH + 4 + 2
#: The Name column (the controller's VARNAME.DAT, issue 11 item 2), when this type has names.
NAME_WIDTH = 16


def widest(var: VarType, s_width: int) -> int:
    """Cells the widest value of ``var`` takes; positions are wider than any screen (they wrap)."""
    if var is VarType.S:
        return s_width  # a double-byte character is two cells wide: never more cells than bytes
    if var.positional:
        return 1000
    return max(len(show_value(v)) for v in EXTREMES[var])


async def read_one(client: Any, var: VarType, index: int) -> Any:
    """One variable, or Unavailable when the controller refuses it (undefined position...)."""
    try:
        return await client.read_variable(var, index)
    except ControllerError as error:
        return Unavailable(error.meaning, undefined=error.code == UNDEFINED_POSITION)


@dataclass
class VariablePage:
    """One page of values as read."""

    var: VarType
    start: int
    values: list[Any]


@dataclass
class FilteredPage:
    """A page of the variables a name filter found, as read."""

    text: str
    start: int
    addresses: list[Address]
    values: list[Any]


def runs(addresses: list[Address]) -> list[list[Address]]:
    """Consecutive addresses of one type together: each run is one plural read."""
    grouped: list[list[Address]] = []
    for address in addresses:
        last = grouped[-1][-1] if grouped else None
        if last is not None and last.var is address.var and last.index + 1 == address.index:
            grouped[-1].append(address)
        else:
            grouped.append([address])
    return grouped


async def read_these(client: Any, addresses: list[Address]) -> list[Any]:
    """The values of scattered variables, a plural read per run (one by one where refused)."""
    values: list[Any] = []
    for run in runs(addresses):
        var, first = run[0].var, run[0].index
        try:
            values += list(await client.read_range(var, first, len(run)))
        except ControllerError:
            values += [await read_one(client, var, a.index) for a in run]
    return values


class Variables(Panel):
    """A paged list of one variable type; Enter edits the selected variable."""

    SCREEN_ID = "variables"
    TITLE = "Variables"
    BINDINGS = [
        Binding("pageup,left_square_bracket", "page(-1)", "Previous page", key_display="PgUp", priority=True,
                show=False),
        Binding("pagedown,right_square_bracket", "page(1)", "Page", key_display="PgUp/PgDn", priority=True),
        ("e", "edit", "Edit"),
        ("g", "jump", "Jump to"),
        Binding("slash", "filter", "Filter by name", key_display="/", show=False),
        Binding("escape", "leave_filter", "Leave the name filter (all variables)", key_display="Esc",
                show=False),
        Binding("n", "reload_names", "Reload names", show=False),
    ]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.var = VarType.B
        self.start = 0
        self.values: dict[int, Any] = {}
        self.filter = ""  # the name filter's text; "" = the pages of one type
        self.matches: list[Address] = []  # every variable the filter found
        self.match_start = 0  # the first of them on the page shown
        self.filtered: dict[Address, Any] = {}  # that page's values, as read

    def compose(self) -> ComposeResult:
        with Horizontal(classes="bar"):
            yield Select([(f"{t.prefix}  {t.description}", t) for t in TYPES], value=VarType.B,
                         allow_blank=False, id="var-type", compact=True)
            yield SteadyInput(placeholder="jump: 25, D010 or a name", id="jump", max_length=40, compact=True)
            # In the jump field's place while filtering (an 80-column bar has no room for both).
            yield SteadyInput(placeholder="filter: part of a name", id="var-filter", max_length=40,
                              compact=True)
            yield Label("", id="var-range")
        yield DataTable(id="var-table", cursor_type="row")

    def on_mount(self) -> None:
        self.query_one("#var-filter", Input).display = False
        self._label()
        self._columns()

    _value_width = 0

    def _wanted_width(self) -> int:
        """The Value column: as wide as the type's widest value, or the room there is (positions,
        an 80-column terminal: they wrap onto more lines of their row instead of running off)."""
        table = self.query_one("#var-table", DataTable)
        room = (table.size.width or self.app.size.width) - AROUND - self._name_width()
        s_width = getattr(self.hses.client, "s_width", 16) if self.hses.client is not None else 16
        types = {a.var for a in self.matches} if self.filter and self.matches else {self.var}
        return max(12, min(max(widest(t, s_width) for t in types), room))

    names: Any = None  # hses_tui.context.Names of this controller (tui/context.py)
    _named = False

    def _name_width(self) -> int:
        """The Name column's width: none while this type has no names (the bare address)."""
        names = self.names
        if self.filter:
            return NAME_WIDTH + 2  # what was found, found by its name
        return NAME_WIDTH + 2 if names and any(a.var is self.var for a in names.variables) else 0

    def _columns(self) -> bool:
        """(Re)make the columns when the Value column must change width; True if it did."""
        width = self._wanted_width()
        named = bool(self._name_width())
        if width == self._value_width and named == self._named:
            return False
        self._value_width, self._named = width, named
        table = self.query_one("#var-table", DataTable)
        if table.row_count and not self._cursor_to:
            self._cursor_to = table.cursor_row  # the rows come back: the cursor stays on its variable
        table.clear(columns=True)
        table.add_column("Address", key="address", width=ADDRESS_WIDTH)
        if named:
            table.add_column("Name", key="name", width=NAME_WIDTH)
        table.add_column("Value", key="value", width=width)
        return True

    def on_names(self, names: Any) -> None:
        self.names = names
        if self.filter:
            self._find(self.filter, keep_page=True)  # the new names may find others
            return
        self._columns()
        if self.values:
            self._show_values()

    def action_reload_names(self) -> None:
        self.hses.context.reload_names()
        self.app.notify("Reading the controller's names again (IONAME.DAT, EXIONAME.DAT, VARNAME.DAT).",
                        timeout=3)

    def _name_cell(self, address: Address) -> Text:
        name = self.names.name_of(address) if self.names else None
        text = Text(name or "", no_wrap=True, overflow="ellipsis")
        if text.cell_len > NAME_WIDTH:
            text.truncate(NAME_WIDTH, overflow="ellipsis")  # the whole name: the editor's title
        return text

    page = PAGE  # rows a page reads: as many as the table shows (widgets/page_size.py)

    def on_resize(self) -> None:
        if self._columns() and (self.values or self.filtered):
            self._show_values()
        self.call_after_refresh(self._fit_page)

    def _fit_page(self) -> None:
        table = self.query_one("#var-table", DataTable)
        page = page_rows(table)
        if page != self.page and self.filter:
            self.page = page
            self.match_start -= self.match_start % page
            self._find(self.filter, keep_page=True)
        elif page != self.page:
            at = self.start + (table.cursor_row if table.row_count else 0)
            self.page = page
            self.go(self.var, at)  # the cursor stays on its variable

    def focus_main(self) -> None:
        self.query_one("#var-table", DataTable).focus()

    def count(self, var: VarType | None = None) -> int:
        """How many of this type the controller has: the configured count (variable-extension
        option, PROTOCOL.md §7) or the standard one."""
        var = var or self.var
        client = self.hses.client
        counts = getattr(getattr(client, "config", None), "variable_counts", None) or {}
        return int(counts.get(var, counts.get(var.prefix, var.default_count)))

    def _label(self) -> None:
        if self.filter:
            set_text(self.query_one("#var-range", Label), Text(self._filter_note()))
            return
        last = min(self.start + self.page, self.count()) - 1
        set_text(self.query_one("#var-range", Label), 
            Text(f"{Address(self.var, self.start)}-{Address(self.var, last)} of {self.count()}"))

    def go(self, var: VarType, index: int) -> None:
        """Show the page holding ``var`` ``index`` with the cursor on it."""
        index = max(0, min(index, self.count(var) - 1))
        self._close_filter()
        self.var = var
        self.start = index - index % self.page
        select = self.query_one("#var-type", Select)
        if select.value != var:
            with select.prevent(Select.Changed):
                select.value = var
        self._cursor_to = index - self.start
        self.values = {}
        self.query_one("#var-table", DataTable).clear()
        self._columns()  # the new type's widest value
        self._label()
        self.hses.poll_now()

    _cursor_to = 0

    def on_select_changed(self, event: Select.Changed) -> None:
        if event.control.id == "var-type" and event.value is not Select.NULL and event.value != self.var:
            self.go(event.value, 0)

    def action_page(self, step: int) -> None:
        if self.filter:
            start = self.match_start + step * self.page
            if 0 <= start < len(self.matches):
                self.match_start = start
                self._find(self.filter, keep_page=True)
            return
        start = self.start + step * self.page
        if 0 <= start < self.count():
            self.go(self.var, start)

    def action_jump(self) -> None:
        if self.filter or self.query_one("#var-filter", Input).display:
            self.go(self.var, self.start)  # a jump goes to a page: the filter ends
        self.query_one("#jump", Input).focus()

    # ------------------------------------------------------------------ the name filter
    def action_filter(self) -> None:
        self.query_one("#jump", Input).display = False
        field = self.query_one("#var-filter", Input)
        field.display = True
        field.focus()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "leave_filter":  # Esc: only while filtering (else it cancels a transfer)
            return bool(self.is_mounted and self.query_one("#var-filter", Input).display)
        return True

    def action_leave_filter(self) -> None:
        self.go(self.var, self.start)  # the page shown before the filter
        self.focus_main()

    def _close_filter(self) -> None:
        field = self.query_one("#var-filter", Input)
        if field.display or self.filter:
            with field.prevent(Input.Changed):
                field.value = ""
            field.display = False
            self.query_one("#jump", Input).display = True
        self.filter, self.matches, self.match_start, self.filtered = "", [], 0, {}

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id != "var-filter":
            return
        text = event.value.strip()
        if text:
            self._find(text)
        elif self.filter:  # emptied: the pages again, the filter field stays for more typing
            self.filter, self.matches, self.match_start, self.filtered = "", [], 0, {}
            self.values = {}
            self.query_one("#var-table", DataTable).clear()
            self._columns()
            self._label()
            self.hses.poll_now()

    def _find(self, text: str, keep_page: bool = False) -> None:
        """Show the variables whose controller name has ``text`` (a page of them, read as usual)."""
        names = self.names
        found = [t for t, _ in names.search(text) if isinstance(t, Address) and t.var in TYPES
                 and t.index < self.count(t.var)] if names else []
        if not keep_page or text != self.filter:
            self.match_start = 0
        self.filter, self.matches = text, found
        self.match_start = min(self.match_start, max(0, len(found) - 1) // self.page * self.page)
        self.filtered = {}
        self.query_one("#var-table", DataTable).clear()
        self._columns()
        self._label()
        self.hses.poll_now()

    def _filter_note(self) -> str:
        if not self.names:
            return "no names loaded (n reads them)"
        if not self.matches:
            return f"no name has {self.filter!r}"
        last = min(self.match_start + self.page, len(self.matches))
        return f"{self.match_start + 1}-{last} of {len(self.matches)} named *{self.filter}*"

    def _by_name(self, text: str) -> Address:
        """The variable named ``text`` (exactly, any case), else the first whose name contains it."""
        names = self.names
        if not names:
            raise InvalidRequest(f"{text!r} is no address (25, D010), and this controller's names are not "
                                 "loaded (n reads them again)")
        exact = [t for t in names.find(text) if isinstance(t, Address)]
        found = exact or [t for t, _ in names.search(text) if isinstance(t, Address)]
        if not found:
            raise InvalidRequest(f"no variable is named {text!r} or has it in its name")
        if len(found) > 1:
            more = ", ".join(names.label(t) for t in found[1:6])
            self.app.notify(f"{len(found)} variables match {text!r}; showing {names.label(found[0])}. "
                            f"Also: {more}{' ...' if len(found) > 6 else ''}", markup=False, timeout=8)
        return found[0]

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "var-filter":
            if not event.value.strip():
                self.action_leave_filter()
            else:
                self.focus_main()  # the filter stays: pick a row, edit, page
            return
        if event.input.id != "jump":
            return
        text = event.value.strip()
        try:
            if text.isdigit():
                address = Address(self.var, int(text))
            else:
                try:
                    address = parse_address(text)
                except InvalidRequest:
                    address = self._by_name(text)
                if address.var not in TYPES:
                    raise InvalidRequest(f"{text}: use the I/O screen for I/O bytes")
            if address.index >= self.count(address.var):
                raise InvalidRequest(f"{address} does not exist (0-{self.count(address.var) - 1})")
        except InvalidRequest as error:
            self.app.notify(str(error), severity="warning", markup=False)
            # A bad entry does not stay to be corrected by accident (issue 11 item 7).
            event.input.clear()
            self.focus_main()
            return
        event.input.clear()
        self.go(address.var, address.index)
        self.focus_main()

    async def read(self, client: Any) -> VariablePage | FilteredPage:
        if self.filter:
            text, start = self.filter, self.match_start
            shown = self.matches[start:start + self.page]
            return FilteredPage(text, start, shown, await read_these(client, shown))
        var, start = self.var, self.start
        count = min(self.page, self.count(var) - start)
        try:
            values = list(await client.read_range(var, start, count))
        except ControllerError:
            # One undefined P/BP/EX (0xB001) fails the whole plural read: read one by one.
            values = [await read_one(client, var, i) for i in range(start, start + count)]
        return VariablePage(var, start, values)

    def show(self, data: VariablePage | FilteredPage) -> None:
        if isinstance(data, FilteredPage):
            if data.text != self.filter or data.start != self.match_start:
                return  # answer for a filter or page the operator has left
            self.filtered = dict(zip(data.addresses, data.values))
        elif self.filter or data.var is not self.var or data.start != self.start:
            return  # answer for a page the operator has left
        else:
            self.values = {data.start + i: v for i, v in enumerate(data.values)}
        self._columns()
        self._show_values()

    def _shown(self) -> list[tuple[Address, Any]]:
        """The rows on screen: the filter's finds, or the page of one type."""
        if self.filter:
            return list(self.filtered.items())
        return [(Address(self.var, i), v) for i, v in self.values.items()]

    def _show_values(self) -> None:
        named = self._named
        rows = [(str(a), (Text(str(a)), *((self._name_cell(a),) if named else ()), Text(show_value(v))))
                for a, v in self._shown()]
        table = self.query_one("#var-table", DataTable)
        reshaped = sync_rows(table, rows)
        if reshaped and self._cursor_to:
            # After the rows are laid out (a cursor moved right after add_row is clamped to 0).
            table.call_after_refresh(table.move_cursor, row=self._cursor_to, animate=False)
            self._cursor_to = 0

    def selected(self) -> Address | None:
        table = self.query_one("#var-table", DataTable)
        if not table.row_count:
            return None
        if self.filter:
            shown = list(self.filtered)
            return shown[table.cursor_row] if table.cursor_row < len(shown) else None
        index = self.start + table.cursor_row
        return Address(self.var, index) if index in self.values else None

    def action_edit(self) -> None:
        address = self.selected()
        if address is None:
            self.app.notify("No variable selected (wait for the page to be read).", severity="warning")
            return
        old = self.filtered[address] if self.filter else self.values[address.index]
        if isinstance(old, Unavailable) and not old.undefined:
            self.app.notify(f"{address} cannot be read {old}, so it is not edited from here.",
                            severity="warning", markup=False)
            return
        self.hses.edit_variable(address, old)

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        self.action_edit()

    def watch_target(self) -> Address | None:
        return self.selected()  # w: pin it to the Dashboard's watch list
