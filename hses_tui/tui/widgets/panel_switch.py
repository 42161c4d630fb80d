"""The Dashboard's panel line below 118 columns: which of the lower panels is shown, and the key.

Below the side-by-side width (screens/overview.py WIDE) the rows under the positions hold one of
the trends, the watch list and the job listing at a time, like the tabs of a tabbed view, and
``l`` shows the next one. This line names them all, the shown one marked by a ``▸`` and reverse
video (not by colour alone), and the keys that act on it. One line, repainted only when it changes.
"""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

from .tables import set_text

#: The lower panels in the order ``l`` steps through them, and how the line names them.
LOWER = ("trends", "watch", "job")
TITLES = {"trends": "Trends", "watch": "Watch list", "job": "Job"}
#: What the shown panel's own keys do, longest first: the first that fits is shown.
KEYS = {"watch": ("w add  d remove  e edit  shift+\u2191\u2193 move", "d remove  e edit  shift+\u2191\u2193 move"),
        "trends": ("newest right, a column a read  v: Trends view", "v: Trends view")}


class PanelSwitch(Static):
    """``show(current, watched)``: ``current`` one of LOWER; ``watched`` how many values are pinned."""

    DEFAULT_CSS = """
    PanelSwitch { height: 1; width: 1fr; }
    """

    _state: tuple[str, int, int] | None = None

    def show(self, current: str, watched: int) -> None:
        state = (current, watched, self.size.width)
        if state == self._state:
            return
        self._state = state
        line = Text(no_wrap=True, overflow="ellipsis")
        for key in LOWER:
            title = TITLES[key] + (f" ({watched})" if key == "watch" and watched else "")
            if key == current:
                line.append(f"\u25b8{title} ", style="bold reverse")
            else:
                line.append(f" {title} ", style="dim")
            line.append(" ")
        line.append(" l next", style="bold")
        room = self.size.width or self.app.size.width - 2
        for keys in KEYS.get(current, ()):
            if line.cell_len + 3 + len(keys) <= room:
                line.append("   " + keys)
                break
        set_text(self, line)

    def on_resize(self) -> None:
        if self._state is not None:
            self.show(*self._state[:2])
