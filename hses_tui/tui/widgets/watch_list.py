"""The Dashboard's watch list: pinned variables, registers, I/O bytes and signals (issue 11 §3).

Each row: the address, its name from the controller's name files (hses_tui/context, when the app
has them), the value and how old it is. The whole list is one session read ("watch"): when it
fails, the panel dims and its header says why (issue 10 item 2); a row added since the last good
read says "not read yet" rather than showing anything. ``w`` on any screen adds; here ``d``
removes, ``shift+up`` / ``shift+down`` move, ``e`` or Enter edits (the Variables screen's editor
and confirmation; a network input toggles as on the I/O screen).
"""

from __future__ import annotations

from typing import Any, Callable

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import DataTable, Static

from hses_tui.context import Signal
from hses_tui.protocol import Address, VarType, io_areas

from ..values import Unavailable, show_value
from ..watch_items import MAX_ITEMS, Item, byte_key
from .tables import set_text, sync_rows

#: Item and Age as wide as their widest text (#20010, "2 min"), Value at least a D variable's width;
#: the Name takes what is left, up to 16 (a wider name is cut with "…" on its one line: the
#: Variables screen shows it whole).
WIDTHS = {"item": 6, "name": 16, "value": 11, "age": 5}
#: Types the Variables screen's editor writes (I/O goes through the signal toggle).
EDITABLE = (VarType.B, VarType.I, VarType.D, VarType.R, VarType.S, VarType.P, VarType.BP, VarType.EX, VarType.M)


def age_words(age: float | None) -> str:
    if age is None:
        return "-"
    return "<1 s" if age < 1 else f"{age:.0f} s" if age < 120 else f"{age / 60:.0f} min"


class WatchTable(DataTable):
    """The rows; the Dashboard's keys act on the row under its cursor (screens/overview.py)."""


class WatchList(Vertical):
    """``items``: in the operator's order. ``on_change(texts)`` is called after every add, removal
    or move (the Dashboard saves them in the profile) and returns a note for the change's toast
    ("" for none); add, remove and move return the words of that one toast."""

    DEFAULT_CSS = """
    WatchList { height: auto; }
    WatchList > .watch-head { height: 1; text-style: bold; }
    WatchList > DataTable { height: auto; max-height: 18; }
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.items: list[Item] = []
        self.values: dict[str, Any] = {}
        self.read_at: dict[str, float] = {}  # the session clock's time of the read of each item
        self.names: Any = None
        self.on_change: Callable[[list[str]], str] = lambda texts: ""

    def compose(self) -> ComposeResult:
        yield Static("", classes="watch-head")
        yield WatchTable(id="watch-table", cursor_type="row", show_cursor=True)

    def _columns(self) -> None:
        """Columns for the room there is (one cell of padding each side of a column, a scrollbar)."""
        table = self.query_one(WatchTable)
        room = (self.size.width or self.app.size.width) - 2 - 8
        name = max(6, min(WIDTHS["name"], room - WIDTHS["item"] - WIDTHS["value"] - WIDTHS["age"]))
        value = max(WIDTHS["value"], min(40, room - WIDTHS["item"] - name - WIDTHS["age"]))
        if getattr(table, "_hses_widths", None) == (name, value):
            return
        table._hses_widths = (name, value)
        table.clear(columns=True)
        table.add_column("Item", key="item", width=WIDTHS["item"])
        table.add_column("Name", key="name", width=name)
        table.add_column("Value", key="value", width=value)
        table.add_column("Age", key="age", width=WIDTHS["age"])

    def on_resize(self) -> None:
        self.refresh_rows(self._now)

    _now: float | None = None

    def on_mount(self) -> None:
        if not self.children:  # removed before its Mount was handled (the app closing): no traceback
            return
        self._head()
        self.refresh_rows(None)

    @property
    def texts(self) -> list[str]:
        return [str(i) for i in self.items]

    def _head(self) -> None:
        head = "Watch list" + (f" ({len(self.items)})" if self.items else "") + "  w adds, d removes"
        set_text(self.query_one(".watch-head", Static), Text(head))

    # ------------------------------------------------------------------ what is watched
    def add(self, item: Item) -> str:
        """Pin ``item``; the words for a notification."""
        if item in self.items:
            return f"{item} is already in the watch list"
        if len(self.items) >= MAX_ITEMS:
            return f"the watch list holds {MAX_ITEMS} items (each is one read a round): remove one first"
        self.items.append(item)
        return self._said(f"{item} added to the watch list", self._changed())

    def selected(self) -> Item | None:
        table = self.query_one(WatchTable)
        if not self.items or not table.row_count:
            return None
        return self.items[min(table.cursor_row, len(self.items) - 1)]

    def remove_selected(self) -> str:
        item = self.selected()
        if item is None:
            return ""
        self.items.remove(item)
        return self._said(f"{item} removed from the watch list", self._changed())

    def move_selected(self, step: int) -> str:
        """Only a note from the save: the move itself shows in the list."""
        item = self.selected()
        if item is None:
            return ""
        at = self.items.index(item)
        to = max(0, min(len(self.items) - 1, at + step))
        if to == at:
            return ""
        self.items.insert(to, self.items.pop(at))
        note = self._changed()
        # At once (the rows are redrawn already): after a refresh, a d or a move pressed meanwhile
        # acted on the item that took the old row.
        self.query_one(WatchTable).move_cursor(row=to, animate=False)
        return f"the watch list is {note}" if note else ""

    def _changed(self) -> str:
        self._head()
        self.refresh_rows(None)
        return self.on_change(self.texts) or ""

    @staticmethod
    def _said(words: str, note: str) -> str:
        return f"{words} ({note})" if note else words

    # ------------------------------------------------------------------ values
    def show_values(self, values: dict[str, Any], at: float, now: float) -> None:
        """A good read of the list at ``at`` (the session clock)."""
        for text, value in values.items():
            self.values[text] = value
            self.read_at[text] = at
        self.refresh_rows(now)

    def name_of(self, item: Item) -> str:
        names = getattr(self.names, "names", self.names)  # a NamesReport or Names
        if names is None or (isinstance(item, Address) and item.var is VarType.IO):
            return ""  # an I/O byte is eight signals, each with its own name
        try:
            return names.name_of(item) or ""
        except Exception:  # a broken names table must never break the Dashboard
            return ""

    _drawn: Any = None

    def refresh_rows(self, now: float | None) -> None:
        """Redraw the rows when a value, a name or a shown age changed (this runs every paint)."""
        self._now = now
        ages = tuple(age_words(None if now is None or t not in self.read_at else now - self.read_at[t])
                     for t in self.texts)
        drawn = (tuple(self.texts), ages, tuple(repr(self.values.get(t)) for t in self.texts), id(self.names),
                 self.size.width)
        if drawn == self._drawn:
            return
        self._drawn = drawn
        self._columns()
        name_width = self.query_one(WatchTable)._hses_widths[0]
        rows = []
        for item in self.items:
            text = str(item)
            value = self.values.get(text)
            at = self.read_at.get(text)
            shown = "not read yet" if at is None else ("ON" if value else "OFF") if isinstance(
                item, Signal) and not isinstance(value, Unavailable) else show_value(value)
            age = None if at is None or now is None else max(0.0, now - at)
            name = Text(self.name_of(item), no_wrap=True, overflow="ellipsis")
            name.truncate(name_width, overflow="ellipsis")
            rows.append((text, (Text(text, style="bold"), name, Text(shown),
                                Text(age_words(age) if at is not None else ""))))
        if not rows:
            rows = [("none", (Text("none", style="dim"), Text(""), Text("w: pin one", style="dim"), Text("")))]
        sync_rows(self.query_one(WatchTable), rows)

    # ------------------------------------------------------------------ editing
    def edit_selected(self) -> None:
        item = self.selected()
        if item is None:
            return
        shell: Any = self.app
        value = self.values.get(str(item))
        if str(item) not in self.read_at:
            self.app.notify(f"{item} has not been read yet; edit it once its value shows.", severity="warning")
            return
        if isinstance(item, Signal):
            byte = self.values.get(byte_key(item))
            area = next((a for a in io_areas(self._model()) if item.byte in a), None)
            if area is None or not area.writable or byte is None:
                where = area.name if area is not None else "no known"
                self.app.notify(f"{item} is in the {where} area: only network inputs can be written "
                                "over HSES.", severity="warning", markup=False)
                return
            shell.toggle_signal(item.byte, item.bit, byte)
            return
        if item.var not in EDITABLE:
            self.app.notify(f"{item} is an I/O byte: toggle its signals on the I/O screen (3), or watch "
                            "one signal (#...) to toggle it here.", severity="warning", markup=False)
            return
        if isinstance(value, Unavailable) and not value.undefined:
            self.app.notify(f"{item} cannot be read {value}, so it is not edited from here.",
                            severity="warning", markup=False)
            return
        shell.edit_variable(item, value)

    def _model(self) -> str:
        info = getattr(self.app, "info", None)
        return str(getattr(info, "family", "") or "").lower() or "yrc1000"

