"""The dashboard's axes lines (widgets/lines.py): literal text, fixed columns, only the rows given."""

from __future__ import annotations

from textual.app import App, ComposeResult

from hses_tui.tui.widgets.lines import Column, LineTable
from tui_helpers import screen_text

COLUMNS = (Column("Axis", 4), Column("Pulse", 10, right=True), Column("Unit", 4))


class LinesApp(App):
    def compose(self) -> ComposeResult:
        yield LineTable(COLUMNS, max_rows=3, id="lines")


async def test_lines_show_literal_text_in_fixed_columns_and_only_as_many_rows_as_given():
    app = LinesApp()
    async with app.run_test(size=(40, 6)) as pilot:
        table = app.query_one("#lines", LineTable)
        assert table.row_count == 0 and screen_text(app).splitlines()[:2] == [" Axis       Pulse  Unit", ""]
        table.show_rows([("[b]S", "-123", "mm"), ("L", "12345678901", "deg")])
        await pilot.pause()
        assert table.row_count == 2 and table.row(0) == ("[b]S", "-123", "mm")
        # Markup is shown literally; numbers right-aligned; a value too wide is cut with an ellipsis.
        assert screen_text(app).splitlines()[:4] == [
            " Axis       Pulse  Unit",
            " [b]S        -123  mm",
            " L     123456789…  deg",
            "",
        ]
        table.show_rows([("S", "-124", "mm")])
        await pilot.pause()
        assert table.row_count == 1
        assert screen_text(app).splitlines()[:3] == [" Axis       Pulse  Unit", " S           -124  mm", ""]
