"""What the Variables and I/O screens share: pages that fill the table's height, a jump field,
and the name filter.

``/`` opens the filter field in the jump field's place (an 80-column bar has no room for both):
only what the controller's names find is listed (issue 11 item 2), a page of it at a time, read
as usual; Esc or an empty filter returns to the pages. ``g`` jumps, and a jump ends the filter.
A page holds as many rows as the table shows (issue 11 item 6): whole rows, none left empty.
"""

from __future__ import annotations

from typing import Any, ClassVar, Generic, TypeVar

from textual.binding import Binding
from textual.widgets import DataTable, Input

from hses_tui.protocol import InvalidRequest

from .base import Panel

T = TypeVar("T")

#: Rows a page reads before the table is laid out, and the bounds after: a page never exceeds
#: MOST (one read a round stays small, PROTOCOL.md §6); a tiny terminal still reads LEAST.
FIRST_PAGE, LEAST, MOST = 16, 4, 64


def page_rows(table: DataTable, row_lines: int = 1) -> int:
    """The rows ``table`` shows whole (its header row taken off), each ``row_lines`` tall (a
    position wraps onto more lines at 80 columns); FIRST_PAGE before layout."""
    height = table.size.height
    if not height:
        return FIRST_PAGE
    return max(LEAST, min(MOST, (height - 1) // max(1, row_lines)))


#: The footer says "PgUp/PgDn Page"; the help says it once, in whole (``system``: no line of its own).
PAGE_KEYS = [
    Binding("pageup,left_square_bracket", "page(-1)", "Previous page", key_display="PgUp", priority=True,
            show=False, system=True),
    Binding("pagedown,right_square_bracket", "page(1)", "Page", key_display="PgUp/PgDn", priority=True,
            tooltip="previous / next page (also [ and ])"),
]


def filter_keys(filtered: str) -> list[Any]:
    """Jump, filter and names keys; ``filtered``: what Esc returns to, in the help's words."""
    return [
        ("g", "jump", "Jump to"),
        Binding("slash", "filter", "Filter by name", key_display="/", show=False),
        Binding("escape", "leave_filter", f"Leave the name filter ({filtered})", key_display="Esc",
                show=False),
        Binding("n", "reload_names", "Reload names", show=False),
    ]


class NameFilter(Generic[T]):
    """The filter's state: its text ("" = the pages), everything the names found, and the first
    of them on the page shown."""

    def __init__(self) -> None:
        self.text = ""
        self.matches: list[T] = []
        self.start = 0

    def __bool__(self) -> bool:
        return bool(self.text)

    def set(self, text: str, found: list[T], page: int, keep_page: bool = False) -> None:
        """New finds for ``text``; the page shown stays where it was if ``keep_page`` (names
        read again, a resize), as far as there are finds."""
        if not keep_page or text != self.text:
            self.start = 0
        self.text, self.matches = text, found
        self.start = min(self.start - self.start % page, max(0, len(found) - 1) // page * page)

    def clear(self) -> None:
        self.text, self.matches, self.start = "", [], 0

    def shown(self, page: int) -> list[T]:
        return self.matches[self.start:self.start + page]

    def turn(self, step: int, page: int) -> bool:
        """Go ``step`` pages on; False when there is no such page."""
        start = self.start + step * page
        if not 0 <= start < len(self.matches):
            return False
        self.start = start
        return True

    def note(self, names_loaded: bool, page: int, noun: str) -> str:
        """The range label's words while filtering."""
        if not names_loaded:
            return "no names loaded (n reads them)"
        if not self.matches:
            return f"no name has {self.text!r}"
        last = min(self.start + page, len(self.matches))
        return f"{self.start + 1}-{last} of {len(self.matches)}{noun} named *{self.text}*"


class NamedPages(Panel):
    """A paged screen with a jump field and a name filter. A screen says which widgets are its
    own (``TABLE_ID``, ``JUMP_ID``, ``FILTER_ID``) and supplies the parts that differ: what the
    names find (``search``), the pages (``_to_pages``, ``turn_page``, ``fit_page``), what a jump
    goes to (``jump_to``) and how the finds are shown (``_found_changed``)."""

    TABLE_ID: ClassVar[str] = ""
    JUMP_ID: ClassVar[str] = ""
    FILTER_ID: ClassVar[str] = ""
    #: The range label's word for the finds: " bytes" ("1-16 of 40 bytes named *WORK*").
    NOUN: ClassVar[str] = ""

    page = FIRST_PAGE  # rows a page reads: as many as the table shows
    row_lines = 1  # the lines of the tallest row shown (wrapped positions: 2 or more)
    names: Any = None  # hses_tui.context.Names of this controller (tui/context.py)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.found: NameFilter[Any] = NameFilter()

    @property
    def filter(self) -> str:
        """The name filter's text; "" = the pages."""
        return self.found.text

    def on_mount(self) -> None:
        self.query_one(f"#{self.FILTER_ID}", Input).display = False

    def focus_main(self) -> None:
        self.query_one(f"#{self.TABLE_ID}", DataTable).focus()

    # ------------------------------------------------------------------ hooks
    def search(self, text: str) -> list[Any]:
        """What this screen lists for the filter ``text`` (the names are loaded)."""
        return []

    def _to_pages(self) -> None:
        """The pages again, as before the filter, read again."""

    def _found_changed(self) -> None:
        """The finds or their page changed: show them (read again)."""

    def turn_page(self, step: int) -> None:
        """Go ``step`` pages on through the pages (not filtering)."""

    def fit_page(self, page: int) -> None:
        """The table shows ``page`` rows now (not filtering): the page follows, the cursor stays
        on its row's address, the rows shown stay until the new page is read."""
        self.page = page

    def jump_to(self, text: str) -> None:
        """Go where the jump field's ``text`` says; InvalidRequest says why not."""

    def _label(self) -> None:
        """The range label."""

    # ------------------------------------------------------------------ the page
    def on_resize(self) -> None:
        self.call_after_refresh(self._fit_page)

    def _fit_page(self) -> None:
        # The rows shown stay until the new page is read: a STALE header taking a line from the
        # table must not blank the values it is about (they stay, dimmed and marked).
        page = page_rows(self.query_one(f"#{self.TABLE_ID}", DataTable), self.row_lines)
        if page == self.page:
            return
        if self.found:
            self.page = page
            self.found.set(self.found.text, self.found.matches, page, keep_page=True)
            self._label()
            self.hses.poll_now()
        else:
            self.fit_page(page)

    def rows_shown(self) -> None:
        """The rows were painted: when they are taller or shorter than before (a page of
        positions, then bytes), the page is fitted again, so that it is all on screen."""
        table = self.query_one(f"#{self.TABLE_ID}", DataTable)
        tallest = max((row.height for row in table.rows.values()), default=self.row_lines)
        if tallest != self.row_lines:
            self.row_lines = tallest
            self.call_after_refresh(self._fit_page)

    def action_page(self, step: int) -> None:
        if not self.found:
            self.turn_page(step)
        elif self.found.turn(step, self.page):
            self._found_changed()

    # ------------------------------------------------------------------ the jump field
    def action_jump(self) -> None:
        if self.found or self.query_one(f"#{self.FILTER_ID}", Input).display:
            self.action_leave_filter()  # a jump goes to a page: the filter ends
        self.query_one(f"#{self.JUMP_ID}", Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == self.FILTER_ID:
            if not event.value.strip():
                self.action_leave_filter()
            else:
                self.focus_main()  # the filter stays: move, edit or toggle, watch
            return
        if event.input.id != self.JUMP_ID:
            return
        try:
            self.jump_to(event.value.strip())
        except InvalidRequest as error:
            self.app.notify(str(error), severity="warning", markup=False)
        # A bad entry does not stay to be corrected by accident (issue 11 item 7); a good one is done.
        event.input.clear()
        self.focus_main()

    def first_named(self, text: str, kind: type, noun: str) -> Any:
        """The ``kind`` (Address, Signal) named ``text`` exactly (any case), else the first whose
        name contains it, saying which others match; None if none (or no names)."""
        names = self.names
        if not names or not text.strip():
            return None
        exact = [t for t in names.find(text) if isinstance(t, kind)]
        found = exact or [t for t, _ in names.search(text) if isinstance(t, kind)]
        if not found:
            return None
        if len(found) > 1:
            more = ", ".join(names.label(t) for t in found[1:6])
            self.app.notify(f"{len(found)} {noun} match {text!r}; showing {names.label(found[0])}. "
                            f"Also: {more}{' ...' if len(found) > 6 else ''}", markup=False, timeout=8)
        return found[0]

    # ------------------------------------------------------------------ the name filter
    def action_filter(self) -> None:
        self.query_one(f"#{self.JUMP_ID}", Input).display = False
        field = self.query_one(f"#{self.FILTER_ID}", Input)
        field.display = True
        field.focus()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "leave_filter":  # Esc: only while filtering (else it cancels a transfer)
            return bool(self.is_mounted and self.query_one(f"#{self.FILTER_ID}", Input).display)
        return True

    def action_leave_filter(self) -> None:
        self._close_filter()
        self._to_pages()
        self.focus_main()

    def _close_filter(self) -> None:
        field = self.query_one(f"#{self.FILTER_ID}", Input)
        if field.display or self.found:
            with field.prevent(Input.Changed):
                field.value = ""
            field.display = False
            self.query_one(f"#{self.JUMP_ID}", Input).display = True
        self.found.clear()

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id != self.FILTER_ID:
            return
        text = event.value.strip()
        if text:
            self._find(text)
        elif self.found:  # emptied: the pages again, the filter field stays for more typing
            self.found.clear()
            self._to_pages()

    def _find(self, text: str, keep_page: bool = False) -> None:
        """List what the controller's names find for ``text`` (a page of it, read as usual)."""
        found = self.search(text) if self.names else []
        self.found.set(text, found, self.page, keep_page)
        self._found_changed()

    def _filter_note(self) -> str:
        return self.found.note(bool(self.names), self.page, self.NOUN)

    def action_reload_names(self) -> None:
        self.hses.context.reload_names()
        self.app.notify("Reading the controller's names again (IONAME.DAT, EXIONAME.DAT, VARNAME.DAT).",
                        timeout=3)
