"""What the scripting commands print: tables for people, JSON for scripts, literal controller text."""

from __future__ import annotations

import sys
from enum import Enum
from pathlib import Path
from typing import Any, Sequence

from hses_tui import protocol as P
from hses_tui.jsonsafe import dumps

from .exits import PROG


def jsonable(value: Any) -> Any:
    """Protocol values as plain JSON: Text as its exact decoded text (JSON escapes control
    characters), enums by name, positions with units. NaN and infinities become flagged nulls
    in ``Output.json`` (hses_tui/jsonsafe.py), never the invalid JSON ``NaN``."""
    kind = type(value)
    if kind in _PLAIN or value is None:  # before the protocol types: `status` loads no others
        return value
    if kind is dict or kind is list:
        return {str(k): jsonable(v) for k, v in value.items()} if kind is dict else [jsonable(v) for v in value]
    if isinstance(value, P.Text):
        return getattr(value, "decoded", value.text)
    if isinstance(value, Enum):
        return value.name
    if isinstance(value, P.Position):
        # "type": the raw data-type number beside the frame name (18/19 are disputed, §4.2);
        # axes a short answer did not carry are null, not 0 (§4.2).
        sent = value.received
        return {"frame": value.frame.name, "type": int(value.frame), "figure": int(value.figure),
                "tool": value.tool, "user_frame": value.user_frame,
                "extended_figure": value.extended_figure,
                "axes": _known(list(value.axes), sent), "values": _known(list(value.values()), sent),
                "units": [value.unit(i) for i in range(len(value.axes))], "received_axes": sent}
    if isinstance(value, P.AxisValues):
        return {"values": _known(list(value.values), value.received), "received_axes": value.received}
    if isinstance(value, P.BasePosition):
        return {"frame": value.frame.name if isinstance(value.frame, Enum) else value.frame,
                "axes": list(value.axes), "values": list(value.values())}
    names = getattr(kind, "_FIELDS", None)  # a plain value class (protocol/_plain.py)
    if names is None and hasattr(kind, "__dataclass_fields__"):
        from dataclasses import fields  # loaded already: it made the value's class
        names = [f.name for f in fields(value)]
    if names is not None:
        return {name: jsonable(getattr(value, name)) for name in names}
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


_PLAIN = (str, int, float, bool)  # exactly these types: an IntEnum, a Figure or a Shown is not plain


def _known(values: list, received: int) -> list:
    return [v if i < received else None for i, v in enumerate(values)]


def format_value(value: Any) -> str:
    """One human-readable cell; controller text is shown literally (the caller never marks it up)."""
    if isinstance(value, P.Text):
        return repr(value.text) if not value.valid else f'"{value.text}"'
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, P.Position):
        values = list(value.values())[:max(value.received, 6)]
        while len(values) > 6 and not values[-1]:  # axes 7/8 are absent on most robots
            values.pop()
        body = " ".join("not sent" if value.axis(i) is None
                        else f"{v:.3f}{value.unit(i)}" if value.frame.cartesian else f"{int(v)}"
                        for i, v in enumerate(values))
        return f"{value.frame_label} tool {value.tool} user {value.user_frame}: {body}"
    if isinstance(value, P.BasePosition):
        return f"{getattr(value.frame, 'name', value.frame)}: " + " ".join(str(a) for a in value.axes)
    return str(value)


_CONTROL = {c: f"\\x{c:02x}" for c in [*range(0x20), *range(0x7F, 0xA0)]}


def literal(text: str) -> str:
    """Controller text made harmless for a terminal: control characters (ESC sequences, bells,
    C1 codes) become visible ``\\xNN`` escapes instead of acting on the screen; bidi, zero-width
    and separator characters become visible too (``protocol.shown``)."""
    return P.shown(text.translate(_CONTROL))


class Output:
    """Tables for people (rich, imported on first use), JSON for scripts; errors to stderr."""

    def __init__(self, as_json: bool) -> None:
        self.as_json = as_json
        self._console = None

    @property
    def console(self):
        if self._console is None:
            from rich.console import Console
            self._console = Console(highlight=False)
        return self._console

    def json(self, value: Any) -> None:
        # Strict JSON: NaN / infinities flagged, DEL, C1, bidi and zero-width escaped (jsonsafe).
        print(dumps(jsonable(value), indent=2))

    def table(self, title: str, columns: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
        from rich.table import Table
        from rich.text import Text
        self.console.print(Text(title, style="bold"))  # above, not wrapped to the table width
        table = Table()
        for column in columns:
            table.add_column(Text(column))
        for row in rows:
            # Text() cells: markup in controller strings is shown, never interpreted.
            table.add_row(*(Text(literal(cell if isinstance(cell, str) else format_value(cell)))
                            for cell in row))
        self.console.print(table)

    def line(self, text: str) -> None:
        if self.as_json:
            return
        from rich.text import Text
        self.console.print(Text(literal(text)))


def error(message: str) -> None:
    print(f"{PROG}: {literal(message)}", file=sys.stderr)


_BAR_EVERY_S = 0.05  # the bar's updates at most this often (rich redraws it at 10 Hz)


def progress_reporter(label: str, enabled: bool, unit: str = "bytes"):
    """A context manager yielding ``progress(done, total)``: a rich bar on a TTY stderr, else None.

    ``unit`` is "bytes" (a transfer) or "files" (a backup: one bar for the whole run)."""
    import contextlib
    from time import monotonic

    @contextlib.contextmanager
    def bar():
        if not enabled or not sys.stderr.isatty():
            yield None
            return
        from rich.console import Console
        from rich.markup import escape
        from rich.progress import (
            BarColumn,
            DownloadColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TransferSpeedColumn,
        )
        counter = (DownloadColumn(), TransferSpeedColumn()) if unit == "bytes" else (
            MofNCompleteColumn(),)
        with Progress(TextColumn("{task.description}"), BarColumn(), *counter,
                      console=Console(stderr=True), transient=True) as prog:
            task = prog.add_task(escape(label), total=None)  # names shown literally
            shown_at = -_BAR_EVERY_S

            def update(done: int, total: int | None, label: str | None = None) -> None:
                # Called per block: rich's update (3 us) was a tenth of a block's time at full
                # speed, and the bar is drawn 10 times a second; the last call always goes.
                nonlocal shown_at
                now = monotonic()
                if now - shown_at < _BAR_EVERY_S and done != total:
                    return
                shown_at = now
                prog.update(task, completed=done, total=total,
                            **({"description": escape(label)} if label else {}))
            yield update
    return bar()
