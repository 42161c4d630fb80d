"""A trend row (widgets/trends.py): a short history is drawn a column a sample, the newest on the
right, padded on the left in the drawing itself: a new sample changes no style, so it costs no
layout pass of the screen (bench 5)."""

from __future__ import annotations

from textual.app import App, ComposeResult

from hses_tui.tui.widgets.trends import LABEL, VALUE, TrendRow
from tui_helpers import screen_text

WIDTH = 40


class RowApp(App):
    def compose(self) -> ComposeResult:
        yield TrendRow("speed", "speed")


async def test_a_short_history_is_padded_on_the_left_without_a_style_change():
    app = RowApp()
    async with app.run_test(size=(WIDTH, 3)) as pilot:
        row = app.query_one(TrendRow)
        room = WIDTH - LABEL - VALUE
        for count in (2, 3, 5):
            row.show([10.0, 20.0, 30.0, 40.0, 50.0][:count], "%")
            await pilot.pause()
            line = screen_text(app).splitlines()[0]
            spark = line[LABEL:LABEL + room]
            assert spark[:room - count].strip() == "", line  # blank on the left
            assert all(c in "▁▂▃▄▅▆▇█" for c in spark[room - count:]), line  # a cell a sample
            assert row.query_one("Sparkline").styles.padding.left == 0  # drawn, not styled
        row.show([float(v % 7) for v in range(room + 5)], "%")  # more than fits: the newest
        await pilot.pause()
        spark = screen_text(app).splitlines()[0][LABEL:LABEL + room]
        assert all(c in "▁▂▃▄▅▆▇█" for c in spark), spark
