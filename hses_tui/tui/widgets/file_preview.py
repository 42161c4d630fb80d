"""A file's preview on the Files screen: the whole job, only the rows on screen rendered.

A Line API widget (Textual's ``ScrollView`` with ``render_line``): a 9,000-line job in one
``Static`` rendered all of its lines at every repaint and restyle (the STALE dimming), seconds a
repaint on a loaded machine while transfers and reads waited (d970e4a cut it to 200 lines
instead). Here a row is styled only when it comes on screen, and kept by row, width and the
widget's style: the dimming (a new style) renders the rows on screen again, nothing else.

Why not one of Textual's own: ``Log`` takes plain strings (no JBI highlighting); ``RichLog``
renders every line when it is written (the whole job up front, again at each width) and scrolls
sideways instead of ending a long line in an ellipsis; ``TextArea`` highlights only through
tree-sitter grammars (INFORM has none) and numbers lines from 1 (the pendant counts NOP as 0).

A job is shown as the pendant numbers it (NOP = 0, context/jobs.py), its ``//NAME`` and
``///DATE`` above, its position data (``//POS``) left out; any other file as its text. Every row
goes through ``safe``: controller text never reaches the terminal raw.
"""

from __future__ import annotations

from typing import Any

from rich.cells import cell_len
from rich.style import Style
from rich.text import Text
from textual.cache import LRUCache
from textual.geometry import Size
from textual.scroll_view import ScrollView
from textual.strip import Strip

from hses_tui.context import parse_job

from ..jbi_syntax import line_text
from .safe_text import safe


class FilePreview(ScrollView, can_focus=True):
    """``show(data, encoding, limit)`` a file; ``clear()``. Scrolls by the arrows, PgUp/PgDn,
    Home/End (ScrollView's bindings) and the mouse wheel."""

    # No sideways scrolling: a long line ends in an ellipsis (the pane is half an 80-column screen).
    DEFAULT_CSS = "FilePreview { height: 1fr; overflow-x: hidden; overflow-y: auto; }"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._header: list[str] = []  # a job's "//NAME ...", "///DATE ..."; none: not a job
        self._numbers: list[int] = []  # a job's line numbers, beside _lines
        self._lines: list[str] = []
        self._number_width = 0
        self._note: list[str] = []  # the last rows: what was left out of a file beyond the limit
        # Rows on screen plus a few pages either way; keyed by (row, width, style).
        self._strips: LRUCache[tuple[int, int, Style], Strip] = LRUCache(1024)

    @property
    def row_count(self) -> int:
        return len(self._head()) + len(self._lines) + len(self._note)

    def _head(self) -> list[str]:
        """The header on one row where it fits, else one phrase a row (at 80 columns the pane
        is 38 wide: the date cut to "2024/05/1..." would hide what the local copy is compared by).
        Measured against the width beside the scrollbar the rows will have, known before the
        scrollbar is (the row count must not depend on itself)."""
        if not self._header:
            return []
        one = "   ".join(self._header)
        region = self.content_region
        rows = 1 + len(self._lines) + len(self._note)  # with the header on one row
        bar = self.styles.scrollbar_size_vertical if rows > region.height else 0
        return [one] if cell_len(one) <= region.width - bar else list(self._header)

    def clear(self) -> None:
        self._note = []
        self._set([], [], [])

    def show(self, data: bytes, encoding: str, limit: int) -> None:
        """The first ``limit`` bytes of a file (a job's instructions, or the text as it is)."""
        # Two short rows: the pane is 38 columns wide at 80.
        self._note = ([f"... {limit:,} of {len(data):,} bytes shown;", "d downloads the whole file"]
                      if len(data) > limit else [])
        job = parse_job(data[:limit], encoding)
        if job.lines:
            header = [f"//NAME {job.name}"] + ([f"///DATE {job.date}"] if job.date else [])
            self._set([line.text for line in job.lines], [line.number for line in job.lines], header)
            return
        text = data[:limit].decode(encoding, errors="replace")
        lines = text.replace("\r\n", "\n").replace("\r", "\n").rstrip("\n").split("\n")
        self._set(lines if text else [], [], [])

    def _set(self, lines: list[str], numbers: list[int], header: list[str]) -> None:
        self._lines, self._numbers, self._header = lines, numbers, header
        self._number_width = len(str(numbers[-1])) if numbers else 0
        self._strips.clear()
        self.scroll_to(0, 0, animate=False, immediate=True)
        self.virtual_size = Size(0, self.row_count)
        self.refresh()

    def on_resize(self) -> None:
        self._strips.clear()  # the header's rows depend on the size, and so do the rows below
        self.virtual_size = Size(0, self.row_count)

    def row_text(self, row: int) -> Text:
        """Row ``row`` as text, styled, neutralised (no control character left)."""
        head = self._head()
        if row < len(head):
            return safe(Text(head[row], style="dim"))
        row -= len(head)
        if row >= len(self._lines):
            return Text(self._note[row - len(self._lines)], style="dim italic")
        if not self._numbers:
            return safe(line_text(self._lines[row]))
        # The whole row dim under its highlighting, as the preview has been drawn from the start.
        text = Text(f"{self._numbers[row]:>{self._number_width}} ", style="dim")
        text.append_text(line_text(self._lines[row]))
        return safe(text)

    def render_line(self, y: int) -> Strip:
        row = self.scroll_offset.y + y
        width = self.scrollable_content_region.width
        style = self.rich_style
        if row >= self.row_count or width <= 0:
            return Strip.blank(width, style)
        key = (row, width, style)
        strip = self._strips.get(key)
        if strip is None:
            strip = self._strips[key] = self._render_row(row, width, style)
        return strip

    def _render_row(self, row: int, width: int, style: Style) -> Strip:
        text = self.row_text(row)
        text.expand_tabs()
        text.truncate(width, overflow="ellipsis")
        return Strip(text.render(self.app.console), text.cell_len).extend_cell_length(width).apply_style(style)

    def notify_style_update(self) -> None:
        super().notify_style_update()
        self._strips.clear()  # a new theme: the old strips are never asked for again
