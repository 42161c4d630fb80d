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


def set_text(widget: Any, text: Text) -> None:
    """Update a Static only when its text really changed (unchanged text costs a repaint)."""
    text = safe(text)
    last = getattr(widget, "_hses_text", None)
    if last is None or last.plain != text.plain or last.spans != text.spans:
        widget._hses_text = text
        widget.update(text)


def sync_rows(table: DataTable, rows: Sequence[tuple[str, Sequence[Any]]]) -> bool:
    """Make ``table`` show ``rows`` (key, cells) in order, touching only what changed.

    Returns True when the set of rows changed shape (rows added or removed)."""
    wanted = [key for key, _ in rows]
    present = [str(key.value) for key in table.rows]
    columns = list(table.columns)
    reshaped = False
    if present != wanted and (set(present) - set(wanted) or present != wanted[: len(present)]):
        # Order or membership differs beyond appending: rebuild (rare: a page change).
        table.clear()
        present = []
        reshaped = True
    with table.app.batch_update():
        for key, cells in rows:
            values = [cell(v) for v in cells]
            if key not in present:
                table.add_row(*values, key=key)
                reshaped = True
                continue
            for column, value in zip(columns, values):
                old = table.get_cell(key, column)
                if str(old) != str(value) or (isinstance(old, Text) and old.style != value.style):
                    table.update_cell(key, column, value)
    return reshaped


class InfoTable(DataTable):
    """A read-only table without a cursor that never takes the keyboard (the screen keeps it)."""

    can_focus = False

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(show_cursor=False, **kwargs)
