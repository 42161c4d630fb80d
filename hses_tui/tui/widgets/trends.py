"""Sparklines of torque per axis, speed override and watched numbers on the Dashboard (issue 11 §5).

One row per value: its label, Textual's Sparkline of its newest samples (one column a sample, so
the terminal's width sets how far back it goes) and its latest read (trend_series.Series.last: the
value the table beside it shows, not the newest sample, which may be 2 s older), or "- refused"
when that read brought none. The row is redrawn only when its text changes (bytes over SSH, bench
5). Rows are added and removed as values appear (axes, the watch list).
"""

from __future__ import annotations

from typing import Any, Sequence

from rich.segment import Segment
from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widgets import Sparkline, Static

from hses_tui.protocol import shown

from ..trend_series import Trends
from .safe_text import one_line
from .safe_text import safe
from .tables import set_text

LABEL = 12
VALUE = 10


def _number(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.2f}"


def latest_text(value: float | None, unit: str, why: str = "") -> str:
    """The number beside a trend: ``-4 %``; ``- refused`` when the latest read brought none."""
    if value is None:
        return f"- {why}" if why else "-"
    return _number(value) + (f" {unit}" if unit else "")


class _Merged:
    """A renderable's segments with neighbours of one style merged: Textual's Sparkline yields one
    segment a cell, and each costs an escape sequence over SSH (bench 5). ``pad`` blank cells on
    the left of each line: a short history keeps a column a sample, the newest on the right."""

    def __init__(self, renderable: Any, pad: int = 0) -> None:
        self.renderable, self.pad = renderable, pad

    def __rich_console__(self, console: Any, options: Any) -> Any:
        lines = list(Segment.split_lines(console.render(self.renderable, options)))
        for index, line in enumerate(lines):
            if self.pad:
                yield Segment(" " * self.pad)
            yield from Segment.simplify(line)
            if index < len(lines) - 1:
                yield Segment.line()


class Trend(Sparkline):
    """Textual's Sparkline, its output merged (see _Merged). Sparkline stretches a short history
    over its whole width (one sample 15 cells wide): it is drawn as wide as it is instead, padded
    on the left, here in the drawing rather than by a padding style (a style change is a layout
    pass of the screen at every sample, bench 5)."""

    def render(self) -> Any:
        sparkline = super().render()
        width = self.size.width
        pad = max(0, width - len(self.data or ())) if self.data and width else 0
        if pad:
            sparkline.width = width - pad
        return _Merged(sparkline, pad)


class TrendRow(Horizontal):
    DEFAULT_CSS = f"""
    TrendRow {{ height: 1; }}
    TrendRow > .trend-label {{ width: {LABEL}; height: 100%; content-align: left bottom; }}
    TrendRow > Sparkline {{ width: 1fr; height: 100%; }}
    TrendRow > .trend-value {{ width: {VALUE}; height: 100%; content-align: right bottom; }}
    /* One colour: the bar's height is the signal, and a run of cells of one style costs one escape
       sequence over SSH instead of one per cell (bench 5). */
    TrendRow > Sparkline > .sparkline--min-color {{ color: $primary; }}
    TrendRow > Sparkline > .sparkline--max-color {{ color: $primary; }}
    """

    def __init__(self, key: str, label: str) -> None:
        super().__init__()
        self.key, self.label = key, label
        self._data: list[float] = []

    def compose(self) -> ComposeResult:
        # The label may quote controller text (an axis name): shown, then cut to the column.
        yield Static(one_line(shown(self.label)[:LABEL - 1]), classes="trend-label")
        # Kept, not queried at mount: a row removed (the app closing, the keys changed) before
        # its Mount is handled has no children left to find (NoMatches, a traceback at close).
        self._line, self._value = Trend([], summary_function=max), Static("", classes="trend-value")
        yield self._line
        yield self._value

    _line: Any = None
    _value: Any = None
    _unit = ""
    _shown = ""

    def on_mount(self) -> None:
        self._draw()

    def on_resize(self) -> None:
        if self._line is not None:  # the room for the history changed: pad it again (_draw)
            self._draw()

    def columns(self) -> int:
        # The sparkline's whole width: a short history is padded on the left inside it (Trend.render).
        width = self._line.outer_size.width if self._line is not None else 0
        return max(1, width or self.app.size.width - LABEL - VALUE - 4)

    _latest = ""

    def show(self, values: Sequence[float], unit: str, latest: str | None = None) -> None:
        """The samples for the sparkline; ``latest``: the text beside it (latest_text), which
        show_latest changes between two samples."""
        data = list(values)
        if latest is not None:
            self._latest = latest
        if data != self._data or unit != self._unit:
            self._data, self._unit = data, unit
            if self._line is not None:  # else on_mount draws it
                self._draw()
        elif latest is not None:
            self.show_latest(latest)

    def show_latest(self, text: str) -> None:
        """The number beside the trend, redrawn only when its text changes (bytes over SSH)."""
        self._latest = text
        if self._value is not None and text != self._shown:
            self._shown = text
            # Its size is fixed (CSS): no layout pass of the whole screen for a new number (bench 5).
            # Right-aligned here, not by content-align: that pads in a segment of its own, one more
            # escape sequence at every new number (86 -> 49 bytes each over SSH).
            self._value.update(safe(Text(text.rjust(VALUE))), layout=False)

    def _draw(self) -> None:
        data = self._data
        # One sample is drawn as a full bar by Sparkline; as two it is a flat line, as it should be.
        # A short history is padded on the left when drawn (Trend.render).
        self._line.data = data * 2 if len(data) == 1 else data
        self.show_latest(self._latest)


class TrendPanel(Vertical):
    """The Dashboard's trends; ``show(trends, keys)`` draws ``keys`` of ``trends`` in that order."""

    DEFAULT_CSS = """
    TrendPanel { height: auto; }
    TrendPanel > .trend-head { height: 1; text-style: bold; }
    """

    def compose(self) -> ComposeResult:
        yield Static("Trends", classes="trend-head")

    keys: list[str] = []  # the rows shown, in order
    _head = ""
    _rows: dict[str, TrendRow] | None = None  # kept here: a query each paint walks the screen's tree

    def rows(self) -> dict[str, TrendRow]:
        if self._rows is None:
            self._rows = {row.key: row for row in self.query(TrendRow)}
        return dict(self._rows)

    def show_latest(self, trends: Trends) -> None:
        """Every row's number from its latest read (between two sparkline paints)."""
        for key, row in (self._rows or {}).items():
            series = trends.series.get(key)
            if series is not None:
                row.show_latest(latest_text(series.last, series.unit, series.why))

    def show(self, trends: Trends, keys: Sequence[str], labels: dict[str, str] | None = None,
             now: float | None = None) -> None:
        rows = self.rows()
        self.keys = list(keys)
        wanted = {key: (labels or {}).get(key) or trends.series[key].label for key in keys}
        for key, row in list(rows.items()):
            # A key now labelled otherwise (another group's axis 1 is not "torque L"): a new row.
            if wanted.get(key) != row.label:
                row.remove()
                del rows[key]
        for key in keys:
            if key not in rows:
                label = wanted[key]
                rows[key] = TrendRow(key, label)
                self.mount(rows[key])
        self._rows = dict(rows)
        for key in keys:
            series, row = trends.series[key], rows[key]
            row.show(series.values(row.columns()), series.unit,
                     latest_text(series.last, series.unit, series.why))
        # A steady header (a changing one is a repaint a second): the span is in the Trends view.
        head = "Trends  newest right, a column a read (at most one every 2 s)  v: Trends view"
        if self._head != head:
            self._head = head
            set_text(self.query_one(".trend-head", Static), Text(head))
