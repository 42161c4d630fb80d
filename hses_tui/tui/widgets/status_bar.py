"""The always-visible status bar: who, how the link is, how old the data is, and the cell's state.

Every state is spelled out in words (SERVO ON / SERVO OFF, HOLD (pendant), STALE...): colour is
only a second signal, never the only one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

from rich.text import Text
from textual.geometry import Region
from textual.widget import Widget

from .safe_text import safe

OK = "bold $success"
#: The round trip shown is the last attempt's, taken at most once a second: at 10 Hz it changes
#: 0 / 1 / 2 ms from one read to the next, and each change is a repaint of the line (bench 5).
RTT_EVERY = 1.0


@dataclass(frozen=True)
class BarState:
    """Everything the status bar shows; the app replaces it, the bar renders it."""

    name: str = ""
    address: str = ""
    model: str = ""
    version: str = ""
    link: str = "OFFLINE"
    rtt_ms: float | None = None  # the round trip of the last single attempt
    retries: int = 0  # read attempts repeated in the last minute (apart from the round trip)
    age_s: float | None = None
    stale: bool = True
    paused: bool = False
    interval_s: float = 0.5
    writes: bool = False
    control: bool = False
    status: Any = None
    problem: str = ""
    extra: tuple[str, ...] = field(default_factory=tuple)
    alarm_text: str = ""  # the newest active alarm's code and name ("1377 ENCODER ..."), alarm_banner.py
    job_line: str = ""  # the executing job's current instruction ("L4 MOVL V=500"), tui/context.py


class _Part(NamedTuple):
    """A piece of the top line; the higher its priority, the sooner it gives way on a narrow terminal."""

    priority: int
    text: str
    style: str = ""
    short: tuple[int, str] | None = None  # a shorter wording kept longer (its own priority)

    def at(self, drop: int) -> "_Part | None":
        """This part as shown when every priority from ``drop`` up gives way (None: not shown)."""
        if self.priority < drop:
            return self
        if self.short is not None and self.short[0] < drop:
            return _Part(self.short[0], self.short[1], self.style)
        return None


def _age(seconds: float | None) -> str:
    if seconds is None:
        return "no data yet"
    if seconds < 1:
        return "data <1s old"  # steadier than tenths at 10 Hz: less to redraw over SSH
    if seconds < 10:
        return f"data {seconds:.1f}s old"
    if seconds < 120:
        return f"data {seconds:.0f}s old"
    return f"data {seconds / 60:.0f}min old"


class StatusBar(Widget):
    """Two lines: identity + link + data age + badge; then mode, cycle, running, servo, hold, alarm."""

    DEFAULT_CSS = """
    StatusBar { height: 2; background: $panel; padding: 0 1; }
    """

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.state = BarState()
        self._shown: Text | None = None
        self._rtt: float | None = None  # the round trip shown (RTT_EVERY)
        self._rtt_at = float("-inf")
        self.clock = time.monotonic  # the real time (a test's fixed session clock stands still)

    def _rtt_shown(self, rtt: float | None) -> float | None:
        """The last attempt's round trip, taken again at most once a second."""
        if rtt != self._rtt and (self._rtt is None or rtt is None
                                 or self.clock() - self._rtt_at >= RTT_EVERY):
            self._rtt, self._rtt_at = rtt, self.clock()
        return self._rtt

    def show(self, state: BarState) -> None:
        rtt = self._rtt_shown(state.rtt_ms)
        if state == self.state and rtt == self._shown_rtt:
            return
        self.state, self._shown_rtt = state, rtt
        # Repaint only the line whose text changed (an RTT of 0.4 vs 0.6 ms is the same "0ms"):
        # every repaint is bytes over the operator's SSH link.
        text = self._compose_text()
        old = self._shown
        if old is not None and text.plain == old.plain and text.spans == old.spans:
            return
        self._shown = text
        lines, was = text.split("\n", allow_blank=True), old.split("\n", allow_blank=True) if old else None
        if was is None or len(was) != len(lines):
            self.refresh()
            return
        for y, (line, before) in enumerate(zip(lines, was)):
            if line.plain != before.plain or line.spans != before.spans:
                self.refresh(Region(0, y, self.size.width, 1))

    _shown_rtt: float | None = None

    def change(self, **changes: Any) -> None:
        self.show(replace(self.state, **changes))

    def _colors(self) -> dict[str, str]:
        theme = self.app.current_theme
        fallback = {"success": "green", "warning": "yellow", "error": "red", "accent": "cyan"}
        return {k: getattr(theme, k, None) or v for k, v in fallback.items()}

    def on_resize(self) -> None:
        # Composed again at the laid-out width, and painted: a state that stops changing after
        # the first layout (a paused replay) must not keep the text fitted to width 0 ("REPLAY …").
        self._shown = self._compose_text()
        self.refresh()

    def render(self) -> Text:
        if self._shown is None:
            self._shown = self._compose_text()
        # The name and address come from the operator's settings, the model and version from the
        # controller: whatever is in them reaches the terminal only as visible symbols.
        return safe(self._shown)

    def _compose_text(self) -> Text:
        s = self.state
        c = self._colors()
        ok, warn, bad, accent = c["success"], c["warning"], c["error"], c["accent"]
        link_style = {"ONLINE": ok, "TIMING OUT": warn}.get(s.link, bad)
        version = s.version.split()[0] if s.version.split() else ""
        # On a narrow terminal the highest priorities go first, one at a time: the poll rate, the
        # version, the address, the retries' long wording (the short one stays), the model, the
        # round trip; the fleet's hint moves to the state line. The link state, the retry count,
        # the data age and the badge stay.
        parts: list[_Part] = [_Part(0, s.name or s.address, "bold")]
        if s.name and s.address and s.name != s.address:
            parts.append(_Part(6, f" {s.address}"))
        if s.model and s.model.casefold() not in s.name.casefold().split():  # "demo-02 YRC1000MICRO": once
            parts.append(_Part(4, f" {s.model}"))
        if version:
            parts.append(_Part(7, f" {version}"))
        parts += [_Part(0, "  "), _Part(0, f" {s.link} ", f"bold reverse {link_style}")]
        if s.link == "ONLINE" and self._rtt is not None:
            parts.append(_Part(3, f" {self._rtt:.0f}ms"))
        if s.retries and s.link != "OFFLINE":
            parts.append(_Part(5, f"  {s.retries} retr{'y' if s.retries == 1 else 'ies'} in the last minute",
                               short=(1, f"  {s.retries} retr{'y' if s.retries == 1 else 'ies'}/min")))
        parts += [_Part(0, "  "), _Part(0, _age(s.age_s), f"bold {warn}" if s.stale else "")]
        if s.stale:
            parts += [_Part(0, " "), _Part(0, " STALE ", f"bold reverse {warn}")]
        parts.append(_Part(8, f"  every {s.interval_s:g}s"))
        # The fleet's hint ("0: 1 other in alarm", tui/fleet.py) here, kept last: after this
        # controller's alarm on the state line, 80 columns cut it to "0". No room: the state line.
        parts += [_Part(2, f"  {item}") for item in s.extra]
        if s.paused:
            parts += [_Part(0, "  "), _Part(0, " PAUSED ", f"bold reverse {warn}")]
        badge, badge_style = "READ-ONLY", f"bold reverse {ok}"
        if s.control and s.writes:
            badge, badge_style = "WRITES+CONTROL", f"bold reverse {bad}"
        elif s.control:
            badge, badge_style = "CONTROL", f"bold reverse {bad}"
        elif s.writes:
            badge, badge_style = "WRITES", f"bold reverse {warn}"
        badge_text = Text(f" {badge} ", style=badge_style)
        # ``size`` is the content's: the padding (0 1) is already outside it.
        width = max(self.size.width, 20)
        room = width - badge_text.cell_len - 1
        for drop in range(9, 0, -1):
            kept = [part for part in (p.at(drop) for p in parts) if part is not None]
            if sum(len(p.text) for p in kept) <= room:
                break
        top = Text(no_wrap=True, overflow="ellipsis")
        for part in kept:
            top.append(part.text, style=part.style)
        if top.cell_len > room:
            top.truncate(room, overflow="ellipsis")
        top.pad_right(room - top.cell_len + 1)
        top.append_text(badge_text)
        spilled = [p.text for p in parts if p.priority == 2 and drop <= 2]

        line = Text(no_wrap=True, overflow="ellipsis")
        st = s.status
        if st is None:
            line.append("controller state unknown" + (f": {s.problem}" if s.problem else ""), style=warn)
            return Text("\n").join([top, line])
        mode = st.mode.value if hasattr(st.mode, "value") else str(st.mode)
        line.append(mode, style="bold")
        if st.command_remote:
            line.append(" REMOTE", style="bold")
        line.append("  ")
        cycle = st.cycle
        line.append(cycle.label if cycle is not None else "CYCLE ?")
        line.append("  ")
        if st.running:
            line.append(" RUNNING ", style=f"bold reverse {ok}")
        else:
            line.append("STOPPED")
        line.append("  ")
        if st.servo_on:
            line.append("SERVO ON", style=f"bold {ok}")
        else:
            line.append("SERVO OFF", style=f"bold {warn}")
        if st.hold_sources:
            line.append("  ")
            line.append(f" HOLD ({', '.join(st.hold_sources)}) ", style=f"bold reverse {warn}")
        if st.alarm:
            line.append("  ")
            line.append(" ALARM ", style=f"bold reverse {bad}")
        if st.error:
            line.append("  ")
            line.append(" ERROR ", style=f"bold reverse {bad}")
        if s.alarm_text:
            alarm = f" {s.alarm_text}"
            # A hint spilled here follows: the alarm's name gives way (whole on the Dashboard's
            # banner and the Alarms screen), its code stays.
            left = width - line.cell_len - sum(len(t) for t in spilled) - (15 if st.speed_limited else 0)
            if spilled and len(alarm) > left:
                alarm = alarm[:max(left - 1, 6)] + "…"
            line.append(alarm, style=f"bold {bad}")
        if st.speed_limited:
            line.append("  SPEED LIMITED", style=accent)
        for text in spilled:
            line.append(text)
        if s.problem:
            line.append(f"  {s.problem}", style=warn)
        if s.job_line:
            line.append(f"  {s.job_line}")
        if s.link == "OFFLINE":
            # No answer for a while: the state is the last one heard, not the cell's now. Said, and
            # shown without its colours (a green RUNNING read as "it runs").
            line = Text(f"last known: {line.plain}", style="dim", no_wrap=True, overflow="ellipsis")
        return Text("\n").join([top, line])
