"""The Trends view's range line (screens/trends.py): one line at any width, the latest value (and
how old it is, when not just read) first, then max, min and the sample count as room allows; at
80 columns "samples" wrapped onto a line of its own."""

from __future__ import annotations

from hses_tui.tui.screens.trends import TrendView, fit
from tui_helpers import monitor


def test_fit_keeps_the_first_parts_and_narrows_the_gaps_first() -> None:
    parts = ["latest 5 % (read 12 s ago)", "max 100 %", "min 0 %", "150 samples"]
    assert fit(parts, 200) == "   ".join(parts)
    assert fit(parts, len("  ".join(parts))) == "  ".join(parts)
    assert fit(parts, 50) == "latest 5 % (read 12 s ago)   max 100 %   min 0 %"
    assert fit(parts, 30) == "latest 5 % (read 12 s ago)"
    assert fit(parts, 10) == parts[0]  # cut by the Static, with …


async def _range_line(mon) -> str:
    await mon.show("dashboard")
    await mon.press("v")
    await mon.until(lambda: isinstance(mon.app.screen, TrendView) and "latest" in mon.text())
    return next(line for line in mon.text().splitlines() if "latest" in line)


async def test_at_80_columns_the_range_line_is_one_line_with_its_sample_count(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        line = await _range_line(mon)
        assert all(word in line for word in ("latest", "max", "min", "sample")), mon.text()
        assert all(len(row) <= 80 for row in mon.text().splitlines())
        assert sum("sample" in row for row in mon.text().splitlines()) == 1


async def test_at_120_columns_the_range_line_has_room_to_spare(tmp_path):
    async with monitor(tmp_path, size=(120, 40)) as mon:
        line = await _range_line(mon)
        assert "   max " in line and "   min " in line and "   " in line.split("min")[1], line
