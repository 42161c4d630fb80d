"""The Dashboard on a big terminal (screens/dashboard_layout.py): from 170 columns the trends take
the width (a column a sample: a longer history) and the side column what the watch list and the
job listing need; at 200x50 the trends were 78 columns wide and the side column 120, mostly empty."""

from __future__ import annotations

from hses_tui.tui.widgets.trends import Trend
from tui_helpers import monitor


def _widths(mon) -> tuple[int, int, int]:
    dashboard = mon.app.panel("dashboard")
    left, right = dashboard.query_one("#dash-left"), dashboard.query_one("#dash-right")
    trend = dashboard.query(Trend).first()
    return left.size.width, right.outer_size.width, trend.size.width


async def test_at_200_columns_the_trends_take_the_width(tmp_path):
    async with monitor(tmp_path, size=(200, 50)) as mon:
        await mon.show("dashboard")
        await mon.until(lambda: "Trends" in mon.text() and "Watch list" in mon.text() and "JOB " in mon.text())
        await mon.until(lambda: mon.app.panel("dashboard").query(Trend))
        left, right, trend = _widths(mon)
        assert left >= 110 and right <= 90, (left, right)
        assert trend >= 85, trend  # a sample a column: about 3 minutes at one every 2 s
        assert left + right <= 200


async def test_at_130_columns_the_side_column_keeps_its_share(tmp_path):
    async with monitor(tmp_path, size=(130, 40)) as mon:
        await mon.show("dashboard")
        await mon.until(lambda: mon.app.panel("dashboard").query(Trend))
        left, right, _ = _widths(mon)
        assert left == 78 and right >= 48, (left, right)
