"""Diff-updating DataTables: only the cells that changed are touched (guides/textual.md §3.5)."""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual.widgets import DataTable

from .safe_text import one_line, safe


def cell(value: Any) -> Text:
    """A literal one-line cell: controller text never goes through markup, and every control
    character in it (line breaks included) is a visible symbol."""
    return one_line(value)


def set_text(widget: Any, text: Text, layout: bool = True) -> None:
    """Update a Static only when its text really changed (unchanged text costs a repaint).
    ``layout=False`` where its size cannot change: no layout pass of the screen (bench 5, T2)."""
    text = safe(text)
    last = getattr(widget, "_hses_text", None)
    if last is None or last.plain != text.plain or last.spans != text.spans:
        widget._hses_text = text
        widget.update(text, layout=layout)


def _lines(table: DataTable, column: Any, value: Text) -> int:
    """How many lines ``value`` takes in ``column`` (wrapped at its width; an auto-width column
    grows instead, see below)."""
    if column.auto_width:
        return value.plain.count("\n") + 1
    if value.cell_len <= column.width and "\n" not in value.plain:
        return 1  # the usual case, without wrapping it
    return max(1, len(value.wrap(table.app.console, max(column.width, 1))))


def sync_rows(table: DataTable, rows: Sequence[tuple[str, Sequence[Any]]]) -> bool:
    """Make ``table`` show ``rows`` (key, cells) in order, touching only what changed.

    Nothing is ever cut off: a value wider than its fixed-width column wraps onto more lines of
    its row (a row's height is set when it is added, so a row whose height must change is added
    again); an auto-width column is re-measured when a value outgrows it (``update_cell`` alone
    keeps the old width, and a grown I000 showed as "-3276").

    Returns True when the set of rows changed shape (rows added or removed, or re-added)."""
    wanted = [key for key, _ in rows]
    present = [str(key.value) for key in table.rows]
    columns = list(table.ordered_columns)
    keys = [c.key for c in columns]
    shaped = [(key, [cell(v) for v in cells]) for key, cells in rows]
    heights = {key: max([_lines(table, c, v) for c, v in zip(columns, values)] or [1]) for key, values in shaped}
    reshaped = False
    cursor = None
    regrown = any(table.rows[key].height != heights[key] for key in wanted if key in table.rows)
    if regrown or (present != wanted and (set(present) - set(wanted) or present != wanted[: len(present)])):
        # Order or membership differs beyond appending (a page change), or a row must grow or
        # shrink: rebuild, keeping the cursor where it was.
        cursor = table.cursor_coordinate if present else None
        table.clear()
        present = []
        reshaped = True
    with table.app.batch_update():
        for key, values in shaped:
            if key not in present:
                table.add_row(*values, key=key, height=heights[key])
                reshaped = True
                continue
            for column, column_key, value in zip(columns, keys, values):
                old = table.get_cell(key, column_key)
                if str(old) != str(value) or (isinstance(old, Text) and old.style != value.style):
                    grows = column.auto_width and value.cell_len > column.content_width
                    table.update_cell(key, column_key, value, update_width=grows)
    if cursor is not None:
        # At once, not after the next refresh: in between, the cursor sat on row 0 of the rebuilt
        # rows, and a key handled then (e, Enter, t) acted on the first row, not the one shown.
        table.move_cursor(row=cursor.row, column=cursor.column, animate=False)
    return reshaped


class InfoTable(DataTable):
    """A read-only table without a cursor that never takes the keyboard (the screen keeps it)."""

    can_focus = False

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(show_cursor=False, **kwargs)
