"""``hses-tui --replay FILE``: the monitor on a recording instead of a controller.

The same app and screens, fed through the session's ``apply`` from a recording (there is no
client: nothing can be written or sent; writes and control are refused as "not armed"). The
session's clock is the recording's time cursor, so every age, STALE mark and log line is in
recorded time: a round recorded without an answer shows the last good values dimmed, exactly as
the live app did. The status bar says REPLAY and the recorded time; a line above the keys shows
the cursor. Keys: space play/pause, , and . a round back / forward, +/- speed (1x-100x),
T jump to a time (03:12), A next alarm, N next change of a value, L the timeline of alarms and
status-bit changes (Enter jumps there).
"""

from __future__ import annotations

import time
from datetime import datetime
from pathlib import Path
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.screen import ModalScreen
from textual.widgets import Label, OptionList, Static
from textual.widgets.option_list import Option

from hses_tui.record import Recording
from hses_tui.record.codec import (alarms_in, axes_in, job_in, position_in, status_in, value_shown)
from hses_tui.record.export import clock_text, parse_time
from hses_tui.record.timeline import Event, next_alarm, next_change, timeline
from hses_tui.session import AlarmsRead, Clock, PanelRead, ReadFailed, StatusRead
from hses_tui.session import LinkChanged as LinkUpdate

from .app import HsesApp
from .updates import _while_shown
from .screens.dashboard import DashboardData
from .screens.dialogs import Prompt

#: Playback speeds of the +/- keys (recorded seconds per second).
SPEEDS = (1, 2, 5, 10, 20, 50, 100)
#: How often the cursor moves while playing (real seconds).
TICK = 0.1


class ReplayClock(Clock):
    """Recorded time: ``monotonic()`` and ``now()`` are the cursor's (ages are recorded ages)."""

    def __init__(self, start: float) -> None:
        self.t = start

    def monotonic(self) -> float:
        return self.t

    def now(self) -> datetime:
        return datetime.fromtimestamp(self.t).astimezone()


class ReplayLine(Static):
    """The time cursor, one line above the keys."""

    DEFAULT_CSS = """
    ReplayLine {
        dock: bottom;
        height: 1;
        background: $warning 30%;
    }
    """


class TimelineScreen(ModalScreen["int | None"]):
    """Alarms raised and cleared, status bits switched, the link: pick one to jump there."""

    BINDINGS = [Binding("escape,L", "cancel", "Close")]
    DEFAULT_CSS = """
    TimelineScreen { align: center middle; }
    TimelineScreen > Static#timeline-title { width: 90%; }
    TimelineScreen OptionList { width: 90%; height: 80%; border: round $accent; }
    """

    def __init__(self, events: list[Event], current: int) -> None:
        super().__init__()
        self.events = events
        self.current = current

    def compose(self) -> ComposeResult:
        yield Label(Text(f"Timeline: {len(self.events)} events (Enter jumps there, Esc closes)",
                         style="bold"), id="timeline-title")
        options = [Option(Text(f"{clock_text(e.t)[11:]}  {e.kind:<6}  {value_shown(e.text)}"), id=str(i))
                   for i, e in enumerate(self.events)]
        yield OptionList(*options, id="timeline")

    def on_mount(self) -> None:
        listing = self.query_one(OptionList)
        listing.focus()
        before = [i for i, e in enumerate(self.events) if e.index <= self.current]
        if before:
            listing.highlighted = before[-1]

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(self.events[int(event.option.id or 0)].index)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ReplayApp(HsesApp):
    """The monitor on ``recording``; ``settings`` only for the theme, folders and mouse."""

    BINDINGS = [
        Binding("comma", "step(-1)", "Round back", key_display=","),
        Binding("full_stop", "step(1)", "Round fwd", key_display="."),
        Binding("T", "jump_time", "Time"),
        Binding("A", "next_alarm", "Next alarm"),
        Binding("N", "next_change", "Next change"),
        Binding("L", "timeline", "Timeline"),
    ]

    def __init__(self, settings: Any, recording: Recording, **kwargs: Any) -> None:
        header = recording.header
        # A file from anywhere: its text reaches the screen only made visible (no raw controls).
        name = value_shown(str(header.get("controller") or header.get("host") or recording.path.name))
        # The recorded watch list is the Dashboard's (fed from each round's values), not the config's.
        watched = tuple(str(w["address"]) for w in header.get("watch") or ()
                        if isinstance(w, dict) and isinstance(w.get("address"), str))
        settings = settings.replace(allow_writes=False, allow_control=False, demo=False,
                                    name=name, host=value_shown(str(header.get("host", ""))),
                                    interval=float(header.get("interval") or settings.interval),
                                    watch=watched, profile="", config_file=None)
        self.recording = recording
        self.replay_clock = ReplayClock(recording.start or 0.0)
        super().__init__(settings, clock=self.replay_clock, **kwargs)
        self.encoding = str(header.get("encoding", "cp932"))
        self.group = str(header.get("group", "R1"))
        self.index = 0
        self.playing = False
        self.speed = 1
        self.moments = timeline(recording)
        self.change_column = "line"
        self._last_tick = time.monotonic()

    # ------------------------------------------------------------------ layout and start
    def compose(self) -> ComposeResult:
        yield from super().compose()
        yield ReplayLine(id="replay-line")

    def _start(self) -> None:  # no client, no poll loop: the recording is the source
        rec = self.recording
        self.session.address = f"recorded, {rec.path.name}"
        self.bar.change(address=f"{self.controller_name}, {value_shown(rec.path.name)}")
        if rec.note:
            self.log_event("app", f"replay of {rec.path.name}: {rec.note}")
        if not rec.rounds:
            self.bar.change(problem="the recording holds no rounds")
            return
        self._register_visible()
        self.set_interval(TICK, self._advance)
        self.move_to(0)

    def _register_visible(self) -> None:
        super()._register_visible()
        if self.recording.rounds and self.is_mounted:
            self.call_later(self.move_to, self.index)  # the screen just shown gets the round too

    # ------------------------------------------------------------------ the cursor
    @property
    def cursor(self) -> float:
        return self.replay_clock.t

    @_while_shown
    def move_to(self, index: int, t: float | None = None) -> None:
        """Show round ``index`` (at recorded time ``t``, default the round's own time)."""
        rec = self.recording
        if not rec.rounds:
            return
        index = min(max(index, 0), len(rec) - 1)
        self.index = index
        self.replay_clock.t = rec.rounds[index].t if t is None else t
        state = rec.state_at(index)
        silent = self.cursor - rec.rounds[index].t > rec.silent_after
        if silent:  # nothing recorded for longer than a snapshot period: nothing is known
            state = {**state, "lost": f"nothing recorded for {self.cursor - rec.rounds[index].t:.0f} s",
                     "link": "OFFLINE"}
        if state.get("lost") or state.get("status") is None:
            good = next((i for i in range(index if silent else index - 1, -1, -1)
                         if not rec.state_at(i).get("lost") and rec.state_at(i).get("status")), None)
            if good is not None:  # the last good values, shown with their age and dimmed
                self._feed(rec.state_at(good), rec.rounds[good].t)
            reason = (str(state["lost"]) if silent else
                      f"no answer (recorded): {state.get('lost') or 'not known'}")
            for key in ("status", *self._dashboard_keys()):
                self.session.apply(ReadFailed(key, reason, self.cursor))
            self.session.apply(LinkUpdate(str(state.get("link") or "OFFLINE")))
        else:
            self._feed(state, self.cursor)
        self._show_cursor()
        self._tick()

    def _dashboard_keys(self) -> tuple[str, ...]:
        try:
            reads = getattr(self.panel("dashboard"), "reads", None)
        except Exception:
            return ("dashboard",)
        return tuple(reads()) if reads is not None else ("dashboard",)

    def _feed(self, state: dict[str, Any], at: float) -> None:
        apply = self.session.apply
        apply(LinkUpdate(str(state.get("link") or "ONLINE")))
        apply(StatusRead(status_in(state["status"]), state.get("rtt_ms"), at))
        alarms = alarms_in(state.get("alarms"), self.encoding)
        if alarms is not None:
            apply(AlarmsRead(tuple(alarms), at))
        data = DashboardData(job=job_in(state.get("job"), self.encoding),
                             pulse=position_in(state.get("pulse")),
                             cartesian=position_in(state.get("cartesian")),
                             torque=axes_in(state.get("torque")), group=self.group)
        for key in self._dashboard_keys():
            apply(PanelRead(key, data, at))
        values = state.get("values")
        if isinstance(values, dict):  # the watched values of that round, as the watch list reads them
            apply(PanelRead("watch", dict(values), at))

    def _show_cursor(self) -> None:
        rec = self.recording
        if not rec.rounds:
            self.query_one("#replay-line", ReplayLine).update(
                Text(f" REPLAY {value_shown(rec.path.name)}: the recording holds no rounds"))
            return
        state = "PLAYING" if self.playing else "PAUSED"
        self.bar.change(name=f"REPLAY {clock_text(self.cursor).replace('T', ' ')}")
        values = rec.state_at(self.index).get("values")
        watched = "  ".join(f"{k}={value_shown(v) if v is not None else '?'}"
                            for k, v in values.items()) if isinstance(values, dict) else ""
        text = (f" REPLAY {state} {self.speed}x  {clock_text(self.cursor)[11:]}  round "
                f"{self.index + 1}/{len(rec)} ({clock_text(rec.start)[11:19]}-{clock_text(rec.stop)[11:19]})"
                f"  {watched + '  │' if watched else '│'} , . step  space play  +/- speed  T time"
                "  A alarm  N change  L timeline")
        try:
            self.query_one("#replay-line", ReplayLine).update(Text(text))
        except Exception:
            pass

    @_while_shown
    def _advance(self) -> None:
        now = time.monotonic()
        elapsed, self._last_tick = now - self._last_tick, now
        if not self.playing:
            return
        rec = self.recording
        t = min(self.cursor + elapsed * self.speed, rec.stop)
        index = rec.index_at(t)
        if t >= rec.stop:
            self.playing = False
        if index != self.index or not self.playing or rec.silent_at(t) != rec.silent_at(self.cursor):
            self.move_to(index, t)
        else:
            self.replay_clock.t = t
            self._show_cursor()

    # ------------------------------------------------------------------ keys
    def action_pause(self) -> None:
        if not self.recording.rounds:
            return
        self.playing = not self.playing
        if self.playing and self.index >= len(self.recording) - 1:
            self.move_to(0)  # at the end: play from the start
        self._last_tick = time.monotonic()
        self._show_cursor()
        self._tick()

    def action_step(self, rounds: int) -> None:
        self.playing = False
        self.move_to(self.index + rounds)

    def action_faster(self) -> None:
        self.speed = next((s for s in SPEEDS if s > self.speed), SPEEDS[-1])
        self._show_cursor()

    def action_slower(self) -> None:
        self.speed = next((s for s in reversed(SPEEDS) if s < self.speed), SPEEDS[0])
        self._show_cursor()

    @property
    def paused_shown(self) -> bool:
        """The status bar's PAUSED is the playback's (tui/updates.py), not the session's polling."""
        return not self.playing

    def jump_to_time(self, text: str) -> str:
        """Move to the time ``text`` (03:12, 03:12:05, ISO, +90s); "" or what is wrong."""
        rec = self.recording
        if not rec.rounds:
            return "the recording holds no rounds"
        try:
            t = parse_time(text, rec.start)
        except ValueError as exc:
            return str(exc)
        if not rec.start <= t <= rec.stop:
            return (f"{text} is outside the recording ({clock_text(rec.start)[11:19]} to "
                    f"{clock_text(rec.stop)[11:19]})")
        self.playing = False
        self.move_to(rec.index_at(t), t)
        return ""

    def action_jump_time(self) -> None:
        def check(text: str) -> str:
            return self.jump_to_time(text) if text.strip() else "type a time, e.g. 03:12"

        self.push_screen(Prompt("Jump to a time", "HH:MM, HH:MM:SS, an ISO date-time or +SECONDS",
                                placeholder=clock_text(self.cursor)[11:19], check=check))

    def action_next_alarm(self) -> None:
        found = next_alarm(self.recording, self.index, self.moments)
        if found is None:
            self.notify("No alarm is raised after this point of the recording.", timeout=4)
            return
        self.playing = False
        self.move_to(found)

    def jump_to_change(self, column: str) -> str:
        """Move to the next change of ``column`` (line, running, D010...); "" or what is wrong."""
        if not self.recording.rounds:
            return "the recording holds no rounds"
        try:
            found = next_change(self.recording, self.index, column)
        except ValueError as exc:
            return str(exc)
        self.change_column = column
        if found is None:
            self.notify(f"{column} does not change after this point.", timeout=4, markup=False)
            return ""
        self.playing = False
        self.move_to(found)
        return ""

    def action_next_change(self) -> None:
        self.push_screen(Prompt("Next change of", "a value: line, job, running, alarm, servo_on, "
                                "D010, torque.S ...", value=self.change_column,
                                check=self.jump_to_change))

    def action_timeline(self) -> None:
        def chosen(index: int | None) -> None:
            if index is not None:
                self.playing = False
                self.move_to(index)

        self.push_screen(TimelineScreen(self.moments, self.index), chosen)


def run_replay(settings: Any, path: "str | Path") -> int:
    """Open the monitor on the recording at ``path``; returns the exit code."""
    import os

    from hses_tui.record import NotARecording

    try:
        recording = Recording.open(path)
    except NotARecording as exc:
        from hses_tui.cli.output import error

        error(str(exc))
        return 2
    os.environ.setdefault("TEXTUAL_ANIMATIONS", "none")
    app = ReplayApp(settings, recording, handle_signals=True)
    result = app.run(mouse=not settings.no_mouse)
    return int(app.return_code or result or 0)


__all__ = ["ReplayApp", "ReplayClock", "SPEEDS", "TimelineScreen", "run_replay"]
