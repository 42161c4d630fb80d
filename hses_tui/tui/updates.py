"""The session's updates on screen: each update becomes a coalescing message (tui/messages.py),
each message reaches the status bar and the panels, at most ``UI_RATE`` repaints a second, and a
1 s tick keeps every age, STALE mark and header line true while nothing arrives.

Mixed into HsesApp (the handlers go by Textual's naming convention, ``on_<message>``, which a
plain mixin keeps; an ``@on`` handler would only be seen on a Textual class itself).
"""

from __future__ import annotations

import functools
import sys
import time
from typing import TYPE_CHECKING, Any, Callable

from rich.text import Text
from textual.css.query import NoMatches
from textual.widgets import Static, TabbedContent

from hses_tui.session import (ALARM_HISTORY, AlarmsRead, Detected, Event, LinkChanged as LinkUpdate, PanelRead,
                              Problem, ReadFailed, StatusRead, Update)

from .messages import (AlarmsUpdated, ControllerDetected, LinkChanged, PanelFailed, PollProblem, ScreenData,
                       StatusUpdated)
from .screens.base import Panel

if TYPE_CHECKING:
    from .shell import AppShell

#: Screen repaints per second at most (the poll rate may be higher).
UI_RATE = 5.0

#: How a screen's header names its parts when several are stale.
PART_NAMES = {"status": "Status", "job": "Job", "positions": "Positions", "torque": "Torque",
              "alarms": "Active alarms", ALARM_HISTORY: "History", "watch": "Watch list"}


def _while_shown(handler: Callable[..., None]) -> Callable[..., None]:
    """Poll results that arrive while the app is shutting down (widgets gone) are dropped."""

    @functools.wraps(handler)
    def wrapper(self: Any, *args: Any) -> None:
        try:
            handler(self, *args)
        except NoMatches:
            pass

    return wrapper


def _terminal_present() -> bool:
    try:
        return sys.stdin is not None and sys.stdin.isatty()
    except (ValueError, OSError):  # closed
        return False


def freshness_text(notes: dict[str, str]) -> str:
    """One header line for a screen's stale parts, in words; "" when every part is fresh.
    Parts that say the same are named together ("Job, Torque STALE 4 s")."""
    stale = {k: v for k, v in notes.items() if v}
    if len(notes) == 1:
        return next(iter(stale.values()), "")
    said: dict[str, list[str]] = {}
    for key, note in stale.items():
        said.setdefault(note, []).append(PART_NAMES.get(key, key))
    return "  ·  ".join(f"{', '.join(names)} {note}" for note, names in said.items())


class ScreenUpdates:
    """The session's updates -> messages -> the bar and the panels (see the module's docstring).

    ``painting``: False while the screens are being replaced (a fleet switching controllers):
    the tick and the paint wait, the data waits in ``_pending``."""

    painting = True

    def _session_update(self: "AppShell", update: Update) -> None:
        """Called by the session (in the poll task or a handler): coalescing messages for the UI,
        so a UI that falls behind shows the newest data, not a queue of old data."""
        if isinstance(update, StatusRead):
            self.post_message(StatusUpdated(update.status, update.rtt_ms))
        elif isinstance(update, PanelRead):
            self.post_message(ScreenData(self._owner.get(update.panel, update.panel), update.data, update.panel))
        elif isinstance(update, AlarmsRead):
            self.post_message(AlarmsUpdated(list(update.alarms)))
        elif isinstance(update, ReadFailed):
            self.post_message(PanelFailed(self._owner.get(update.panel, update.panel), update.reason))
        elif isinstance(update, LinkUpdate):
            self.post_message(LinkChanged(update.state))
        elif isinstance(update, Detected):
            self.post_message(ControllerDetected(update.info))
        elif isinstance(update, Problem):
            self.post_message(PollProblem(update.text))
        elif isinstance(update, Event):
            log = self.built("log")  # not built yet: it shows the session's events when it is
            if log is not None:
                log.add(update)

    @_while_shown
    def on_status_updated(self: "AppShell", message: StatusUpdated) -> None:
        # The round trip of the last single attempt, as the README says; retries are counted
        # apart ("3 retries in the last minute"), never folded into the figure (issue 10 item 3).
        rtt = message.rtt_ms
        self.bar.change(status=message.status, rtt_ms=round(rtt) if rtt is not None else None,
                        retries=self.session.retries_last_minute(), problem="")
        self._tick()
        dashboard = self.built("dashboard")
        if dashboard is not None:
            dashboard.on_status(message.status)

    @_while_shown
    def on_controller_detected(self: "AppShell", message: ControllerDetected) -> None:
        info = message.info
        self.bar.change(model=getattr(info, "family", "") if getattr(info, "family", "?") != "?" else "",
                        version=str(getattr(info, "software_version", "")))
        for panel in self.built_panels():
            panel.on_detected(info)

    @_while_shown
    def on_alarms_updated(self: "AppShell", message: AlarmsUpdated) -> None:
        alarms, dashboard = self.built("alarms"), self.built("dashboard")
        if alarms is not None:
            if self.session.new_alarms:
                alarms.activated()  # a new alarm is also a new history entry: re-read it
            alarms.show_active(self.alarms)
        if dashboard is not None:
            dashboard.show_alarms(self.alarms)  # alarms first (screens/overview.py)
        from .widgets.alarm_banner import headline, newest

        latest = newest(self.alarms)
        self.bar.change(alarm_text=headline(latest) if latest is not None else "")

    def _catch_up(self: "AppShell", panel: Panel) -> None:
        """A screen built late (panes.py) is told at once what the handlers here told the built
        ones while it was not there, from the session's latest: never shown empty or old. Its
        own reads start when it is shown (navigation.py); until read, its header says so."""
        session = self.session
        if session.info is not None:
            panel.on_detected(session.info)
        names = getattr(self.context, "names", None)
        if names is not None:
            panel.on_names(names)
        if session.status is not None:
            panel.on_status(session.status)
        if panel.SCREEN_ID == "alarms":
            panel.show_active(self.alarms)
        elif panel.SCREEN_ID == "dashboard":
            panel.show_alarms(self.alarms)

    @_while_shown
    def on_panel_failed(self: "AppShell", message: PanelFailed) -> None:
        self._tick()

    def on_screen_data(self: "AppShell", message: ScreenData) -> None:
        # Paint at most UI_RATE times a second whatever the poll rate: the newest data wins
        # (guides/textual.md §3.5: fewer repaints = less CPU and fewer bytes over SSH).
        key = (message.screen_id, message.key)
        if message.data is None and self._pending.get(key) is not None:
            return  # "nothing new" (messages.ScreenData): the result waiting is still the newest
        self._pending[key] = message.data
        if self._paint_timer is None:
            delay = self._next_paint - time.monotonic()
            if delay > 0.001:
                self._paint_timer = self.set_timer(delay, self._paint_screen_data)
            else:
                self._paint_timer = True
                self.call_later(self._paint_screen_data)

    @_while_shown  # a paint still queued while the app quits finds widgets gone: dropped
    def _paint_screen_data(self: "AppShell") -> None:
        self._paint_timer = None
        if not self.painting:
            return  # kept in _pending, or forgotten with the screens (forget_screens)
        self._next_paint = time.monotonic() + 1.0 / UI_RATE
        pending, self._pending = self._pending, {}
        for (screen_id, key), data in pending.items():
            try:
                panel = self.panel(screen_id)
            except NoMatches:
                continue
            panel.show_read(key, data)
        self._show_freshness()

    @_while_shown
    def on_link_changed(self: "AppShell", message: LinkChanged) -> None:
        self.bar.change(link=message.state)
        self._tick()

    @_while_shown
    def on_poll_problem(self: "AppShell", message: PollProblem) -> None:
        self.bar.change(problem=message.text)

    # ------------------------------------------------------------------ the 1 s tick: ages and STALE
    @_while_shown
    def _tick(self: "AppShell") -> None:
        if not self.painting:
            return  # timers fire on their own tasks, also while the screens are being replaced
        if self.handle_signals and not _terminal_present():
            self._terminal_gone()  # the terminal went away without a SIGHUP: do not spin
            return
        self.session.refresh_link()
        session = self.session
        offline = self.bar.state.link == "OFFLINE"
        # Everything dims while the status is stale or the link is down; each part also dims
        # by itself (_show_freshness), whatever the others do.
        status_stale = session.stale("status") or offline
        parts = ["status", *self._visible_parts()]
        age = session.oldest_age(parts)  # the bar's age is the oldest visible part's
        # The bar's STALE goes by the ages, each part's against its own threshold (a part read
        # every 5 s is not STALE at 3 s); a part whose last read failed dims and says so at once,
        # in its own header; one lost read on a lossy link does not blink the whole bar.
        stale = offline or age is None or any(session.too_old(part) for part in parts)
        self.bar.change(age_s=age, stale=stale, paused=self.paused_shown, interval_s=self._interval,
                        retries=session.retries_last_minute())
        self.query_one("#panes", TabbedContent).set_class(status_stale, "-stale")
        self._show_freshness()
        self.context.tick()

    @property
    def paused_shown(self: "AppShell") -> bool:
        """What the status bar's PAUSED says: the session's polling (a replay: its playback)."""
        return self._paused

    def _visible_parts(self: "AppShell") -> list[str]:
        try:
            return list(self.panel(self.active_id).parts())
        except NoMatches:
            return []

    @_while_shown
    def _show_freshness(self: "AppShell") -> None:
        """The visible screen's parts: dimmed while stale, and its header says why in words."""
        screen_id = self.active_id
        panel = self.panel(screen_id)
        parts = panel.parts()
        if not parts:
            return
        notes = {key: self.session.freshness(key) for key in parts}
        panel.show_freshness(notes)
        note = self.query_one(f"#{screen_id}-freshness", Static)
        text = freshness_text(notes)
        if str(note.content) != text:
            note.update(Text(text))
        note.display = bool(text)
        # The header's line is the blank one under a paged screen's bar (app.tcss): the table keeps
        # its height, so the page does not shrink and grow by a row as a part goes stale and fresh.
        panel.set_class(bool(text), "-freshness-shown")
