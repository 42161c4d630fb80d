"""The Trends view (``v`` on the Dashboard): one trended value, tall, with a time axis (issue 11 §5).

The values are those of the Dashboard's trends (torque per axis, speed override, watched numbers),
samples of good reads only. The time axis gives the real age of the samples at its ends and
middle (a gap in the reads squeezes the plot; the labels stay true). ``z`` changes the time span.
The range line's latest is the latest read (as on the Dashboard), marked with its part's STALE
words and dimmed while that part is stale; its max and min are those of every read in the span.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import OptionList, Sparkline, Static
from textual.widgets.option_list import Option

from ..trend_series import Trends, span_words
from ..widgets.status_bar import StatusBar
from ..widgets.tables import set_text

SPANS = (60.0, 300.0, 900.0, 3600.0)


def ago(seconds: float) -> str:
    if seconds < 1:
        return "now"
    return f"-{int(seconds) // 60}:{int(seconds) % 60:02d}"


def time_axis(width: int, oldest: float, newest: float, now: float) -> str:
    """``-4:58 ... -2:29 ... now`` under a plot ``width`` cells wide."""
    left, mid, right = ago(now - oldest), ago(now - (oldest + newest) / 2), ago(now - newest)
    line = [" "] * max(width, len(left) + len(mid) + len(right) + 2)
    line[:len(left)] = left
    start = (len(line) - len(mid)) // 2
    line[start:start + len(mid)] = mid
    line[len(line) - len(right):] = right
    return "".join(line)


def fit(parts: Sequence[str], width: int) -> str:
    """``parts``, the most important first, on one line of ``width`` cells: three spaces between
    them, else two, else the last ones left out (the first is kept: the Static cuts it with …)."""
    for count in range(len(parts), 0, -1):
        for gap in ("   ", "  "):
            line = gap.join(parts[:count])
            if len(line) <= width:
                return line
    return parts[0] if parts else ""


class TrendView(Screen):
    BINDINGS = [Binding("escape,v,q", "close", "Back"), Binding("z", "span", "Time span")]

    # The title wraps where it is longer than the screen (80 columns cut "Esc: back" off); the
    # range line is one line that fits its width (fit: at 80 columns "samples" wrapped alone),
    # "no samples ..." wraps.
    DEFAULT_CSS = """
    TrendView { layout: vertical; }
    TrendView #trend-title { height: auto; text-style: bold; padding: 0 1; }
    TrendView #trend-body { height: 1fr; }
    TrendView #trend-keys { width: 24; height: 1fr; }
    TrendView #trend-plot { width: 1fr; padding: 0 1; }
    TrendView #trend-range { height: auto; }
    TrendView #trend-line { height: 1fr; }
    TrendView #trend-axis { height: 1; color: $text-muted; }
    """

    def __init__(self, trends: Trends, keys: Sequence[str], clock: Any,
                 freshness: Callable[[str], str] | None = None) -> None:
        """``freshness(key)``: "" while the part ``key`` is read from is fresh, else its header's
        words ("STALE 4 s: no answer to the R1 torque read")."""
        super().__init__()
        self.trends, self.keys, self.clock = trends, list(keys), clock
        self.freshness = freshness or (lambda key: "")
        self.span = SPANS[1]
        self.key = self.keys[0] if self.keys else ""

    def compose(self) -> ComposeResult:
        # The status bar stays on screen (link, STALE, HOLD): a copy of the one underneath, which
        # the app keeps up to date, taken every time the view is drawn (once a second).
        yield StatusBar(id="trend-status-bar")
        yield Static("", id="trend-title")
        with Horizontal(id="trend-body"):
            yield OptionList(*[Option(Text(self.trends.series[k].label), id=k) for k in self.keys],
                             id="trend-keys")
            with Vertical(id="trend-plot"):
                yield Static("", id="trend-range")
                yield Sparkline([], id="trend-line", summary_function=max)
                yield Static("", id="trend-axis")

    def _bar_below(self) -> StatusBar | None:
        stack = self.app.screen_stack
        below = stack[stack.index(self) - 1] if self in stack and stack.index(self) > 0 else None
        try:
            return below.query_one("#status-bar", StatusBar) if below is not None else None
        except Exception:
            return None

    def on_mount(self) -> None:
        self.set_interval(1.0, self.draw)
        self.query_one(OptionList).focus()
        self.draw()

    def on_option_list_option_highlighted(self, event: OptionList.OptionHighlighted) -> None:
        self.key = event.option.id or ""
        self.draw()

    def on_resize(self) -> None:
        self.draw()  # the range line fits the new width

    def action_span(self) -> None:
        self.span = SPANS[(SPANS.index(self.span) + 1) % len(SPANS)]
        self.draw()

    def action_close(self) -> None:
        self.dismiss()

    @staticmethod
    def _latest(series: Any, unit: str, now: float, note: str) -> str:
        """``latest 5 %``: the latest read (not the newest sample), how old when not just read,
        ``STALE`` when its part is; ``latest - (refused)`` when that read brought no value."""
        if series.last is None:
            return f"latest - ({series.why or 'not read'})"
        old = now - series.last_at
        mark = note.split(":")[0] if note else "" if old < 3 else f"read {old:.0f} s ago"
        return f"latest {series.last:g}{unit}" + (f" ({mark})" if mark else "")

    def draw(self) -> None:
        below = self._bar_below()
        if below is not None:
            self.query_one(StatusBar).show(below.state)
        now = self.clock.monotonic()
        series = self.trends.get(self.key)
        title = Text(f"Trends: {series.label if series else 'nothing trended yet'}   last "
                     f"{span_words(self.span)} (z changes it), the highest value of each column   "
                     "Esc: back")
        set_text(self.query_one("#trend-title", Static), title)
        samples = series.since(now - self.span) if series else []
        values = [v for _, v in samples]
        # One sample is drawn as a full block by Sparkline; as two it is a flat line, as it should be.
        self.query_one("#trend-line", Sparkline).data = values * 2 if len(values) == 1 else values
        unit = f" {series.unit}" if series and series.unit else ""
        note = self.freshness(self.key) if series else ""
        if samples:
            lo, hi = series.range_since(now - self.span) or (min(values), max(values))
            room = self.query_one("#trend-range").size.width or self.app.size.width - 26
            count = f"{len(values)} sample{'s' if len(values) != 1 else ''}"
            head = Text(fit([self._latest(series, unit, now, note), f"max {hi:g}{unit}", f"min {lo:g}{unit}",
                             count], room), no_wrap=True, overflow="ellipsis")
            if note:  # the part's read failed or is old: why, as the Dashboard's header says it
                head.append("\n" + note)
            axis = time_axis(self.query_one("#trend-axis").size.width, samples[0][0], samples[-1][0], now)
        else:
            head = Text("no samples in this time span (values are sampled while the Dashboard is read)")
            axis = ""
        for part in ("#trend-range", "#trend-line"):
            self.query_one(part).set_class(bool(note) or bool(series and series.last is None), "-stale-part")
        set_text(self.query_one("#trend-range", Static), head)
        set_text(self.query_one("#trend-axis", Static), Text(axis))
