"""Sparklines of torque per axis, speed override and watched numbers on the Dashboard (issue 11 §5).

One row per value: its label, Textual's Sparkline of its newest samples (one column a sample, so
the terminal's width sets how far back it goes) and its latest value. The header says how much
time the rows cover. Rows are added and removed as values appear (axes, the watch list).
"""

from __future__ import annotations

from typing import Any, Sequence

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widgets import Sparkline, Static

from ..trend_series import Trends, span_words
from .tables import set_text

LABEL = 12
VALUE = 10


def _number(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.2f}"


class TrendRow(Horizontal):
    DEFAULT_CSS = f"""
    TrendRow {{ height: 1; }}
    TrendRow > .trend-label {{ width: {LABEL}; }}
    TrendRow > Sparkline {{ width: 1fr; }}
    TrendRow > .trend-value {{ width: {VALUE}; text-align: right; }}
    """

    def __init__(self, key: str, label: str) -> None:
        super().__init__()
        self.key, self.label = key, label
        self._data: list[float] = []

    def compose(self) -> ComposeResult:
        yield Static(Text(self.label[:LABEL - 1]), classes="trend-label")
        yield Sparkline([], summary_function=max)
        yield Static("", classes="trend-value")

    def columns(self) -> int:
        return max(1, self.query_one(Sparkline).size.width or self.app.size.width - LABEL - VALUE)

    def show(self, values: Sequence[float], unit: str) -> None:
        data = list(values)
        if data != self._data:
            self._data = data
            self.query_one(Sparkline).data = data
        set_text(self.query_one(".trend-value", Static),
                 Text(f"{_number(data[-1] if data else None)}{(' ' + unit) if unit and data else ''}"))


class TrendPanel(Vertical):
    """The Dashboard's trends; ``show(trends, keys)`` draws ``keys`` of ``trends`` in that order."""

    DEFAULT_CSS = """
    TrendPanel { height: auto; }
    TrendPanel > .trend-head { height: 1; text-style: bold; }
    """

    def compose(self) -> ComposeResult:
        yield Static("Trends", classes="trend-head")

    def rows(self) -> dict[str, TrendRow]:
        return {row.key: row for row in self.query(TrendRow)}

    def show(self, trends: Trends, keys: Sequence[str], labels: dict[str, str] | None = None,
             now: float | None = None) -> None:
        rows = self.rows()
        for key, row in rows.items():
            if key not in keys:
                row.remove()
        for key in keys:
            if key not in rows:
                label = (labels or {}).get(key) or trends.series[key].label
                rows[key] = TrendRow(key, label)
                self.mount(rows[key])
        span = 0.0
        for key in keys:
            series, row = trends.series[key], rows[key]
            data = series.values(row.columns())
            row.show(data, series.unit)
            if len(data) > 1:
                first = series.samples[-len(data)][0]
                span = max(span, (now if now is not None else series.samples[-1][0]) - first)
        head = "Trends" + (f"  last {span_words(span)}, a column a read (at most one a second)  v: Trends view" if span else
                           "  v: Trends view")
        set_text(self.query_one(".trend-head", Static), Text(head))
