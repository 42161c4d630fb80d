"""screen_text reads the compositor's lines; Textual's SVG screenshot of the same screen says the same.

The SVG is what screen_text parsed before (issue 14: 8 ms a call). Here it is parsed cell for cell: a
<text> element starts at its x, and each character takes its cells (a CJK character two), so the
reference is the terminal's text. The old parser put each character one column on, which shifted
what follows a wide character in the same element; on text without wide characters both agree.
"""

from __future__ import annotations

import html
import re

from rich.cells import cell_len
from tui_helpers import monitor

from hses_tui.tui.screen_text import screen_text

_TEXT = re.compile(r'<text class="[^"]*" x="([\d.]+)" y="[\d.]+" textLength="[\d.]+" '
                   r'clip-path="url\(#terminal-\d+-line-(\d+)\)">([^<]*)</text>')
_CELL_WIDTH = 12.2  # pixels per column in Textual's SVG export


def svg_text(app) -> str:
    """The app's SVG screenshot as text, cell for cell (the second cell of a wide character empty)."""
    width, height = app.size
    cells = [[" "] * width for _ in range(height)]
    for x, row, content in _TEXT.findall(app.export_screenshot()):
        column = round(float(x) / _CELL_WIDTH)
        for char in html.unescape(content).replace("\xa0", " "):
            if column >= width:  # the line's end ("\n" in a cell of its own)
                break
            cells[int(row)][column] = char
            for following in range(column + 1, column + cell_len(char)):
                cells[int(row)][following] = ""
            column += cell_len(char)
    return "\n".join("".join(line).rstrip() for line in cells)


async def test_the_dashboard_at_80x24_reads_as_its_screenshot(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.until(lambda: "ONLINE" in mon.text())
        await mon.pilot.pause()
        text = screen_text(mon.app)
        assert text == svg_text(mon.app)
        assert len(text.splitlines()) == 24 and "Dashboard" in text


async def test_a_dialog_over_a_screen_reads_as_its_screenshot(tmp_path):
    from hses_tui.tui.screens.help import Help

    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.press("question_mark")
        await mon.until(lambda: isinstance(mon.app.screen, Help))
        await mon.pilot.pause()
        text = screen_text(mon.app)
        assert mon.app._background_screens, "the help is drawn over the dashboard"
        assert text == svg_text(mon.app)
        lines = text.splitlines()
        assert "Everywhere" in text and "SERVO OFF" in lines[1] and "Hold" in lines[-1]  # and under it


async def test_wide_names_read_as_the_terminal_shows_them(tmp_path):
    async with monitor(tmp_path, size=(100, 30)) as mon:
        await mon.jump("variables", "S000")
        await mon.until(lambda: "品番" in mon.text(), message="the variable names never came")
        await mon.pilot.pause()
        text = screen_text(mon.app)
        assert text == svg_text(mon.app)
        header = next(line for line in text.splitlines() if "Value" in line)
        line = next(line for line in text.splitlines() if "品番" in line)
        assert line.index("SHIFT A") == header.index("Value") - 2  # 2 characters of 2 cells each
        assert cell_len(line[:line.index("SHIFT A")]) == cell_len(header[:header.index("Value")])
