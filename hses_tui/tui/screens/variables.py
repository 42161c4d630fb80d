"""Screen 4, Variables: B, I, D, R, S, P, BP, EX and registers M, a page at a time (plural reads).

``/`` filters by the controller's names (VARNAME.DAT, issue 11 item 2): only the variables whose
name has the text are listed (any type, address order); the pages, the jump field and the filter
are the I/O screen's too (named_pages.py)."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import DataTable, Label, Select

from hses_tui.protocol import Address, ControllerError, InvalidRequest, VarType, parse_address

from ..values import Unavailable, show_value
from ..widgets.steady_input import SteadyInput
from ..widgets.tables import set_text, sync_rows
from .named_pages import PAGE_KEYS, NamedPages, filter_keys
from .page_reads import FoundPage, VariablePage, read_one, read_variables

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


class Variables(NamedPages):
    """A paged list of one variable type; Enter edits the selected variable."""

    SCREEN_ID = "variables"
    TITLE = "Variables"
    TABLE_ID, JUMP_ID, FILTER_ID = "var-table", "jump", "var-filter"
    BINDINGS = [*PAGE_KEYS, ("e", "edit", "Edit"), *filter_keys("all variables")]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.var = VarType.B
        self.start = 0
        self.values: dict[int, Any] = {}  # the page's values: index -> value
        self.filtered: dict[Address, Any] = {}  # the filter's page of finds, as read

    def compose(self) -> ComposeResult:
        with Horizontal(classes="bar"):
            yield Select([(f"{t.prefix}  {t.description}", t) for t in TYPES], value=VarType.B,
                         allow_blank=False, id="var-type", compact=True)
            yield SteadyInput(placeholder="jump: D010 or name", id="jump", max_length=40, compact=True)
            yield SteadyInput(placeholder="filter: part of a name", id="var-filter", max_length=40,
                              compact=True)
            yield Label("", id="var-range")
        yield DataTable(id="var-table", cursor_type="row")

    def on_mount(self) -> None:
        self._label()
        self._columns()

    # ------------------------------------------------------------------ columns
    _value_width = 0
    _named = False

    def _wanted_width(self) -> int:
        """The Value column: as wide as the type's widest value, or the room there is (positions,
        an 80-column terminal: they wrap onto more lines of their row instead of running off)."""
        table = self.query_one("#var-table", DataTable)
        room = (table.size.width or self.app.size.width) - AROUND - self._name_width()
        s_width = getattr(self.hses.client, "s_width", 16) if self.hses.client is not None else 16
        types = {a.var for a in self.found.matches} if self.found.matches else {self.var}
        return max(12, min(max(widest(t, s_width) for t in types), room))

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
        self._kept_row = self.under_cursor() or self._kept_row  # the rows come back: it stays on its variable
        table.clear(columns=True)
        table.add_column("Address", key="address", width=ADDRESS_WIDTH)
        if named:
            table.add_column("Name", key="name", width=NAME_WIDTH)
        table.add_column("Value", key="value", width=width)
        return True

    def _name_cell(self, address: Address) -> Text:
        name = self.names.name_of(address) if self.names else None
        text = Text(name or "", no_wrap=True, overflow="ellipsis")
        if text.cell_len > NAME_WIDTH:
            text.truncate(NAME_WIDTH, overflow="ellipsis")  # the whole name: the editor's title
        return text

    def on_names(self, names: Any) -> None:
        self.names = names
        if self.filter:
            self._find(self.filter, keep_page=True)  # the new names may find others
            return
        self._columns()
        if self.values:
            self._show_values()

    def on_resize(self) -> None:
        if self._columns() and (self.values or self.filtered):
            self._show_values()

    # ------------------------------------------------------------------ pages
    def count(self, var: VarType | None = None) -> int:
        """How many of this type the controller has: the configured count (variable-extension
        option, PROTOCOL.md §7) or the standard one."""
        var = var or self.var
        client = self.hses.client
        counts = getattr(getattr(client, "config", None), "variable_counts", None) or {}
        return int(counts.get(var, counts.get(var.prefix, var.default_count)))

    def _label(self) -> None:
        if self.filter:
            text = self._filter_note()
        else:
            last = min(self.start + self.page, self.count()) - 1
            text = f"{Address(self.var, self.start)}-{Address(self.var, last)} of {self.count()}"
        set_text(self.query_one("#var-range", Label), Text(text, no_wrap=True, overflow="ellipsis"))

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
        self._cursor_at = Address(var, index)
        self._to_pages()

    #: The variable a jump put the cursor on, until its row is shown for the page asked. None:
    #: nothing pending (the cursor stays on the variable it is on, as drawn, whatever the rows).
    _cursor_at: Address | None = None
    #: The rows shown are the page before a refit (the new page is not read yet).
    _kept_rows = False
    #: The variable the cursor was on when new columns took the rows away.
    _kept_row: Address | None = None

    def fit_page(self, page: int) -> None:
        # A jump's variable not yet shown (go() then a refit before the rows came) is where it goes.
        target = self._cursor_at or self.under_cursor()
        at = target.index if target is not None and target.var is self.var else self.start
        self.page = page
        self.start = at - at % page  # the page holding the variable the cursor is on (or goes to)
        self._kept_rows = bool(self.values)
        self._label()
        self.hses.poll_now()

    def turn_page(self, step: int) -> None:
        start = self.start + step * self.page
        if 0 <= start < self.count():
            self.go(self.var, start)

    def on_select_changed(self, event: Select.Changed) -> None:
        if event.control.id == "var-type" and event.value is not Select.NULL and event.value != self.var:
            self.go(event.value, 0)

    def jump_to(self, text: str) -> None:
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
        self.go(address.var, address.index)

    def _by_name(self, text: str) -> Address:
        if not self.names:
            raise InvalidRequest(f"{text!r} is no address (25, D010), and this controller's names are not "
                                 "loaded (n reads them again)")
        found = self.first_named(text, Address, "variables")
        if found is None:
            raise InvalidRequest(f"no variable is named {text!r} or has it in its name")
        return found

    # ------------------------------------------------------------------ the name filter's parts
    def search(self, text: str) -> list[Address]:
        return [t for t, _ in self.names.search(text) if isinstance(t, Address) and t.var in TYPES
                and t.index < self.count(t.var)]

    def _to_pages(self) -> None:
        self.values, self.filtered, self._kept_row = {}, {}, None
        self.query_one("#var-table", DataTable).clear()
        self._columns()  # the type's widest value
        self._label()
        self.hses.poll_now()

    _found_changed = _to_pages  # the finds' page: the same steps (the filter is in self.found)

    # ------------------------------------------------------------------ read and show
    async def read(self, client: Any) -> VariablePage | FoundPage:
        if self.filter:
            text, start = self.filter, self.found.start
            shown = self.found.shown(self.page)
            return FoundPage(text, start, shown, await read_variables(client, shown))
        var, start = self.var, self.start
        count = min(self.page, self.count(var) - start)
        try:
            values = list(await client.read_range(var, start, count))
        except ControllerError:
            # One undefined P/BP/EX (0xB001) fails the whole plural read: read one by one.
            values = [await read_one(client, var, i) for i in range(start, start + count)]
        return VariablePage(var, start, values)

    def show(self, data: VariablePage | FoundPage) -> None:
        """The rows of an answer for the page or finds shown now; others are dropped."""
        if isinstance(data, FoundPage):
            if data.text != self.filter or data.start != self.found.start:
                return  # answer for a filter or page the operator has left
            self.filtered = dict(zip(data.found, data.values))
        elif (self.filter or data.var is not self.var or data.start != self.start
              or len(data.values) != min(self.page, self.count(data.var) - data.start)):
            return  # answer for a page the operator has left (or of the size before a refit)
        else:
            self.values = {data.start + i: v for i, v in enumerate(data.values)}
        self._kept_rows = False
        self._columns()
        self._show_values(answered=True)

    def _shown(self) -> list[tuple[Address, Any]]:
        """The rows on screen: the filter's finds, or the page of one type."""
        if self.filter:
            return list(self.filtered.items())
        return [(Address(self.var, i), v) for i, v in self.values.items()]

    def _show_values(self, answered: bool = False) -> None:
        """The rows: ``answered`` when they are the answer for the page now asked (not the rows
        kept from before a refit), so a pending cursor is placed for good."""
        named = self._named
        rows = [(str(a), (Text(str(a)), *((self._name_cell(a),) if named else ()), Text(show_value(v))))
                for a, v in self._shown()]
        table = self.query_one("#var-table", DataTable)
        kept, self._kept_row = self._kept_row or self.under_cursor(), None  # as drawn: the operator's
        sync_rows(table, rows)
        target = self._cursor_at
        placed = target is not None and str(target) in table.rows
        goal = target if placed else kept
        if goal is not None and str(goal) in table.rows:
            # At once, with the rows: a key handled before the next refresh (e, Enter, w) acts on
            # the row the cursor is drawn on (it was moved after a refresh: e opened P000 for P001).
            table.move_cursor(row=table.get_row_index(str(goal)), animate=False)
        if answered or (placed and not self._kept_rows):
            self._cursor_at = None  # done (rows kept from before a refit: again on the new page's)
        self.rows_shown()

    def under_cursor(self) -> Address | None:
        """The variable of the row the cursor is on, as shown (the rows kept from before a refit
        too: the page's start has moved on, the rows not yet)."""
        table = self.query_one("#var-table", DataTable)
        if not table.row_count:
            return None
        return parse_address(str(table.ordered_rows[table.cursor_row].key.value))  # the key: str(address)

    def selected(self) -> Address | None:
        """The variable the cursor is drawn on, if its value is read."""
        address = self.under_cursor()
        if address is None or self.filter:
            return address if address in self.filtered else None
        return address if address.var is self.var and address.index in self.values else None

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
