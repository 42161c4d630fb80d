"""The screen as plain text, as the terminal shows it (tests, fault runs, scripts).

Read from the compositor's full update, the lines of segments ``App.export_screenshot`` prints
before it builds its SVG (same call, same background screens under a modal): building the SVG and
parsing it back cost ~8 ms a call, in every wait that reads the screen (issue 14: the suite's CPU).
A wide character (CJK) is one character in the text and two cells on the screen, as a terminal
shows it; tests/tui/test_tui_screen_text.py checks the text against the SVG cell for cell.
"""

from __future__ import annotations

from typing import Any


def screen_lines(app: Any) -> list[str]:
    """What the terminal shows, one string per line, trailing blanks dropped."""
    update = app.screen._compositor.render_update(full=True, screen_stack=app._background_screens)
    return ["".join([segment.text for strip in line for segment in strip if not segment.control])
            .replace("\xa0", " ").rstrip()  # the SVG route read a no-break space as a space
            for line in update.strips]


def screen_text(app: Any) -> str:
    """What the terminal shows, as plain text lines."""
    return "\n".join(screen_lines(app))
