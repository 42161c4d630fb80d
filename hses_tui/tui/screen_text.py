"""The screen as plain text, read back from the app's own SVG screenshot (tests, fault runs, scripts)."""

from __future__ import annotations

import html
import re
from typing import Any

_TEXT = re.compile(r'<text class="[^"]*" x="([\d.]+)" y="[\d.]+" textLength="[\d.]+" '
                   r'clip-path="url\(#terminal-\d+-line-(\d+)\)">([^<]*)</text>')
_CELL_WIDTH = 12.2  # pixels per column in Textual's SVG export


def screen_text(app: Any) -> str:
    """What the terminal shows, as plain text lines."""
    svg = app.export_screenshot()
    width, height = app.size
    lines = [[" "] * width for _ in range(height)]
    for x, line, content in _TEXT.findall(svg):
        column = round(float(x) / _CELL_WIDTH)
        row = int(line)
        for offset, char in enumerate(html.unescape(content).replace("\xa0", " ")):
            if 0 <= row < height and 0 <= column + offset < width:
                lines[row][column + offset] = char
    return "\n".join("".join(chars).rstrip() for chars in lines)
