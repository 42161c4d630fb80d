"""Proposal T1, as an experiment: the app with the dashboard's axes drawn as one Static per line.

``python -m bench.experiments.axes_lines ARGS`` starts ``hses-tui ARGS`` with the dashboard's
``sync_rows`` replaced: the DataTable is hidden and its rows are shown as Static lines, each
updated only when its text changes (DataTable.update_cell refreshes the whole table, header
included). Used by ``bench.experiments.app_bytes``; nothing of the app is changed on disk.
"""

from __future__ import annotations

import sys
from typing import Any

from rich.text import Text

WIDTHS = (4, 10, 3, 11, 4, 8, 7)  # the dashboard's column widths
HEAD = ("Axis", "Pulse", "", "Cartesian", "Unit", "Torque %", "Pos err")


def line(cells: Any) -> str:
    out = []
    for width, cell in zip(WIDTHS, cells):
        text = str(cell)
        right = isinstance(cell, Text) and cell.justify == "right"
        out.append(text.rjust(width) if right else text.ljust(width))
    return " " + "  ".join(out)


def sync_rows(table: Any, rows: Any) -> bool:
    from textual.widgets import Static

    lines = getattr(table, "_lines", None)
    if lines is None:
        table.display = False
        head = Static(Text(line(HEAD), style="bold"))
        table.parent.mount(head, after=table)
        lines, previous = [], head
        for _ in range(8):
            widget = Static("")
            table.parent.mount(widget, after=previous)
            lines.append(widget)
            previous = widget
        table._lines, table._shown = lines, [None] * 8
    for i, (_key, cells) in enumerate(list(rows)[:8]):
        text = line(cells)
        if table._shown[i] != text:
            table._shown[i] = text
            lines[i].update(text, layout=False)
    return False


def main() -> int:
    import hses_tui.tui.screens.dashboard as dashboard
    from hses_tui.cli import main as cli_main

    dashboard.sync_rows = sync_rows
    return cli_main(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
