"""A fixed-column table drawn as one Static per line, each repainted only when its text changes.

Why not a DataTable: ``DataTable.update_cell`` refreshes the whole table, header included, and
every cell carries its own colour codes, so each repaint of the moving axes rewrote ~2.9 KB
(bench/RESULTS.md, proposal T1). One line per Static writes only the lines that changed.
"""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from hses_tui.protocol import shown


class Column:
    """One column: heading, width in cells, and whether values are right-aligned (numbers)."""

    __slots__ = ("heading", "width", "right")

    def __init__(self, heading: str, width: int, right: bool = False) -> None:
        self.heading, self.width, self.right = heading, width, right


class LineTable(Vertical):
    """A header line and up to ``max_rows`` value lines in fixed columns, laid out as a DataTable is
    (one cell of padding each side), without a cursor and never taking the keyboard."""

    DEFAULT_CSS = """
    LineTable { height: auto; width: auto; }
    LineTable > .line-head { height: 1; width: auto; text-style: bold; background: $panel; color: $foreground; }
    LineTable > .line-row { height: 1; width: auto; }
    """
    can_focus = False

    def __init__(self, columns: Sequence[Column], max_rows: int, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.columns = tuple(columns)
        self._max_rows = max_rows
        self._cells: list[tuple[str, ...] | None] = [None] * max_rows
        self._lines: list[Static] = []

    def compose(self) -> ComposeResult:
        yield Static(Text(self._format([c.heading for c in self.columns])), classes="line-head")
        for _ in range(self._max_rows):
            line = Static(Text(""), classes="line-row")
            line.display = False  # shown once it has a row
            self._lines.append(line)
            yield line

    @property
    def row_count(self) -> int:
        """How many value lines are shown."""
        return sum(1 for cells in self._cells if cells is not None)

    def row(self, index: int) -> tuple[str, ...]:
        """The cells of line ``index`` as shown (before padding)."""
        cells = self._cells[index]
        if cells is None:
            raise IndexError(index)
        return cells

    def show_rows(self, rows: Sequence[Sequence[Any]]) -> None:
        """Show ``rows`` (cells as str or Text; only their plain text is used, never markup, with
        control characters as visible symbols)."""
        rows = list(rows)[: self._max_rows]
        for index, line in enumerate(self._lines):
            cells = tuple(shown(c) for c in rows[index]) if index < len(rows) else None
            if cells == self._cells[index]:
                continue
            shape_changes = (cells is None) != (self._cells[index] is None)
            self._cells[index] = cells
            if cells is None:
                line.display = False
                continue
            # Every line has the same width, so only a line appearing needs a new layout.
            line.update(Text(self._format(cells)), layout=shape_changes)
            line.display = True

    def _format(self, cells: Sequence[str]) -> str:
        out = []
        for column, text in zip(self.columns, cells):
            if len(text) > column.width:
                text = text[: column.width - 1] + "…"
            out.append(text.rjust(column.width) if column.right else text.ljust(column.width))
        return " " + "  ".join(out) + " "
