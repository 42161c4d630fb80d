"""FleetApp: the monitor for several controllers (``--host A --host B``, ``--fleet NAME``,
``--demo N``). The overview (screens/fleet.py) lists them all; Enter opens one controller's
screens, every one of them as in the one-controller app, by switching the shell's current
session (HsesApp.session); 0 or Escape goes back.

Trust and safety across the switch:
- the screens are built afresh for the controller opened (recompose), and a message its
  predecessor's session posted before the switch is dropped on arrival, so no value of one
  controller is ever shown under another's name;
- arming writes or control is for one controller at a time: arming one disarms any other (the
  confirmation says so), and the status bar names the open controller beside its badge;
- in the overview, no action of a controller's screens is available (no hidden session to act on);
- a switch waits while a write, control command or transfer is in progress on the open one.
"""

from __future__ import annotations

import asyncio
import functools
import time
from typing import Any, Iterable, Sequence

from rich.text import Text
from textual import on, work
from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.css.query import NoMatches
from textual.message import Message
from textual.screen import Screen

from hses_tui.fleet import ALARM, Fleet, Member
from hses_tui.session import AlarmsRead, Clock, Update

from .app import PANELS, HsesApp
from .operator import ARMED_WORDS
from .screens.dialogs import Confirm
from .screens.base import Panel
from .screens.fleet import Overview
from .screens.help import Help
from .values import same_value, show_value
from .widgets.keys_bar import KeysBar

#: Worker groups that work for the controller shown; a switch cancels them (a file list, a name
#: file or a job listing of one controller must never land on another's screens).
SWITCH_CANCELS = ("files", "names", "job listing")

#: Seconds between two repaints of the overview at most (ages in it change once a second).
OVERVIEW_PAINT = 0.5


class FleetApp(HsesApp):
    """``settings``: one Settings per controller (hses_tui.config), or ``demo``: that many
    simulated controllers in this process (``settings[0]`` gives the interval and the folders).
    ``fleet``: a ready Fleet (tests); its sessions' clock should be ``clock``."""

    BINDINGS = [Binding("0,escape", "fleet", "Fleet", key_display="0")]

    def __init__(self, settings: Sequence[Any], *, demo: int = 0, fleet: Fleet | None = None,
                 clock: Clock | None = None, handle_signals: bool = False, demo_motion: bool = True) -> None:
        super().__init__(settings[0], clock=clock, handle_signals=handle_signals)
        self.session.unsubscribe(self._session_update)  # the placeholder session; members replace it
        self.demo_count, self.demo_motion = demo, demo_motion
        self.fleet = fleet if fleet is not None else (None if demo else Fleet.of(settings, self.clock))
        self.overview_shown = True
        self.filter_text = ""
        self._posting: Any = None  # the session whose update is being turned into messages
        self._switching = False
        self._dirty = True
        self._painted = 0.0

    # ------------------------------------------------------------------ layout
    def compose(self):
        for widget in super().compose():
            if isinstance(widget, KeysBar):
                yield Overview(self.filter_text, id="fleet")
            yield widget

    @property
    def overview(self) -> Overview:
        return self.query_one("#fleet", Overview)

    def _apply_view(self) -> None:
        shown = self.overview_shown
        self.overview.display = shown
        self.query_one("#panes").display = not shown
        self.bar.display = not shown
        if shown:
            self.overview.focus_main()

    async def on_mount(self) -> None:  # before HsesApp.on_mount (Textual calls both)
        self._apply_view()
        self.set_interval(OVERVIEW_PAINT, self._paint_overview)

    # ------------------------------------------------------------------ the fleet's sessions
    @work(group="connect", exit_on_error=False)
    async def _start(self) -> None:
        if self.fleet is None:
            from hses_tui.fleet.demo import demo_fleet

            try:
                self.fleet = await demo_fleet(self.demo_count, self.settings, self.clock, self.demo_motion)
            except (ValueError, OSError) as error:
                self.notify(f"the demo could not start: {error}", severity="error", markup=False)
                return
        for member in self.fleet.members:
            member.session.actions.same, member.session.actions.show = same_value, show_value
            member.session.subscribe(functools.partial(self._member_update, member))
        self._use(self.fleet.members[0])
        await self.fleet.open()
        self._dirty = True
        self._paint_overview()
        self._poll_fleet()

    @work(exclusive=True, group="fleet", exit_on_error=False)
    async def _poll_fleet(self) -> None:
        assert self.fleet is not None
        await self.fleet.run()

    async def on_unmount(self) -> None:  # before HsesApp.on_unmount
        self.workers.cancel_group(self, "fleet")
        if self.fleet is not None:
            await self.fleet.close()

    def _member_update(self, member: Member, update: Update) -> None:
        """Every member's updates mark the overview for repaint; the open one's also feed its screens."""
        self._dirty = True
        if not self.overview_shown and not self._switching and member.session is self.session:
            self._posting = member.session
            try:
                self._session_update(update)
            finally:
                self._posting = None
        elif isinstance(update, AlarmsRead) and member.session.new_alarms and not self.overview_shown:
            alarm = member.session.new_alarms[0]
            self.notify(f"{member.name}: alarm {alarm.code:04d} {alarm.name}", title="Alarm elsewhere",
                        severity="warning", markup=False, timeout=8)

    def post_message(self, message: Message) -> bool:
        if self._posting is not None:
            message._hses_session = self._posting  # type: ignore[attr-defined]
        return super().post_message(message)

    @on(Message)
    def _drop_foreign(self, message: Message) -> None:
        # A message from the session shown before the switch (posted, not yet handled): dropped,
        # so it never paints another controller's data under this one's name.
        owner = getattr(message, "_hses_session", None)
        if owner is not None and owner is not self.session:
            message.prevent_default()

    def _focus_panel(self, screen_id: str) -> None:
        if self.overview_shown:
            self.overview.focus_main()
        else:
            super()._focus_panel(screen_id)

    @property
    def screens_shown(self) -> bool:
        """In the overview no controller's screen is read (tui/navigation.py)."""
        return not self.overview_shown

    def _use(self, member: Member) -> None:
        self.show_session(member.session, member.settings, member.name, member.client)

    # ------------------------------------------------------------------ the overview
    def _paint_overview(self) -> None:
        if self.fleet is None or not self.overview_shown and not self._dirty:
            return
        now = time.monotonic()
        if not self._dirty and now - self._painted < 1.0:
            return  # nothing new; ages are repainted once a second
        self._dirty, self._painted = False, now
        for member in self.fleet.members:
            member.session.refresh_link()
        rows = self.fleet.rows()
        armed = self.fleet.armed()
        words = ("Armed: " + ", ".join(f"{what.lower().replace('+', ' and ')} on {m.name}" for m, what in armed)
                 if armed else "Nothing armed: read-only (arm one controller from its screens, ctrl+p)")
        if self.overview_shown:
            try:
                self.overview.show(rows, words)
            except NoMatches:
                return
        else:
            others = [r for r in rows if r.severity == ALARM and r.name != self.controller_name]
            # Short: on the bar's link line at 80 columns (widgets/status_bar.py).
            extra = (f"0: {len(others)} other{'s' if len(others) != 1 else ''} in alarm",) if others else (
                "0 fleet",)
            try:
                if self.bar.state.extra != extra:
                    self.bar.change(extra=extra)
            except NoMatches:
                pass

    @on(Overview.FilterChanged)
    def _filter(self, message: Overview.FilterChanged) -> None:
        self.filter_text = message.text

    @on(Overview.Open)
    async def _open(self, message: Overview.Open) -> None:
        await self.open_controller(message.name)

    async def open_controller(self, name: str) -> None:
        """Show controller ``name``'s screens (the overview stops reading its job meanwhile)."""
        assert self.fleet is not None
        member = self.fleet.member(name)
        if member.client is None:
            self.notify(member.problem or f"{name} is not connected yet", title=name, severity="warning",
                        markup=False)
            return
        for group in SWITCH_CANCELS:
            self.workers.cancel_group(self, group)
        self.forget_screens()
        self._leave_context()
        self._use(member)
        self.fleet.overview(member, False)
        self._switching = True  # its updates reach its screens once they are all there
        self.overview_shown = False
        try:
            await self.recompose()  # fresh screens: nothing of the previous controller stays on them
            # Each screen is composed and mounted by its tab on its own task: wait for all of them.
            deadline = time.monotonic() + 10.0
            while not self._screens_ready() and time.monotonic() < deadline:
                await asyncio.sleep(0.005)
        finally:
            self._switching = False
        self._apply_view()
        session = member.session
        info = session.info
        self._fill_bar()
        self.call_after_refresh(self._fill_bar)  # again once laid out: the bar fits its text to its width
        if info is not None:
            for panel in self.built_panels():
                panel.on_detected(info)
        alarms = self.built("alarms")  # the screens not built yet are told when they are (panes.py)
        if session.alarms and alarms is not None:
            alarms.show_active(session.alarms)
        self._enter_context()
        self._dirty = True
        self._paint_overview()
        self._register_visible()
        self.poll_now()
        self._tick()
        self.call_after_refresh(self._focus_panel, self.active_id)
        session.log("app", "opened from the fleet overview")

    @property
    def painting(self) -> bool:
        """The shell's tick and paint (timers, on their own tasks) wait while a switch waits for
        the new screens (tui/updates.py)."""
        return not self._switching

    def _screens_ready(self) -> bool:
        try:
            panels = list(self.query(Panel))
        except NoMatches:
            return False
        return bool(panels) and all(p.is_mounted for p in panels)  # the shown one (tui/panes.py)

    def _leave_context(self) -> None:
        """The previous controller's names and job listing (tui/context.py) stop following it."""
        context = getattr(self, "context", None)
        listener = getattr(context, "on_update", None)
        if listener is not None:
            self.session.unsubscribe(listener)

    def _enter_context(self) -> None:
        """A fresh context for the controller opened: its own names and job, loaded for it (the
        cached copy at once); nothing of another controller's is kept."""
        context = getattr(self, "context", None)
        if context is None:
            return
        self.context = type(context)(self)
        self.session.subscribe(self.context.on_update)
        start = getattr(self.context, "start", None)
        if start is not None:
            start()

    def _fill_bar(self) -> None:
        """The status bar says which controller this is, and all that is known of it now."""
        session, info = self.session, self.session.info
        try:
            bar = self.bar
        except NoMatches:
            return
        bar.change(name=self.controller_name, address=self.address_label, link=session.link,
                   status=session.status, rtt_ms=round(session.rtt_ms) if session.rtt_ms is not None else None,
                   model=getattr(info, "family", "") if getattr(info, "family", "?") != "?" else "",
                   version=str(getattr(info, "software_version", "")) if info is not None else "",
                   interval_s=self._interval, writes=self._perm("writes"), control=self._perm("control"))
        bar._shown = None  # recomposed at its laid-out width
        bar.refresh()

    def action_fleet(self) -> None:
        """0 / Escape: back to the overview (in the overview, Escape empties the filter)."""
        if self.overview_shown:
            self.overview.clear_filter()
            return
        busy = self.session.slots.any
        if busy:
            self.notify(f"Wait: {busy} is still in progress on {self.controller_name}.", severity="warning",
                        markup=False)
            return
        self.forget_screens()
        for group in SWITCH_CANCELS:
            self.workers.cancel_group(self, group)
        self._leave_context()
        assert self.fleet is not None
        self.fleet.overview(self.fleet.member(self.controller_name), True)
        self.overview_shown = True
        self._dirty = True
        self._apply_view()
        self._paint_overview()
        self.overview.highlight(self.controller_name)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        # In the overview no controller is open: the actions of a controller's screens (and of
        # the one-controller shell) are not available, whatever they are.
        if self.overview_shown and action != "fleet":
            owner = next((cls for cls in type(self).__mro__ if f"action_{action}" in cls.__dict__), None)
            if owner is not None and owner not in (FleetApp, App) and not owner.__module__.startswith("textual"):
                return False
        return super().check_action(action, parameters)

    def action_help(self) -> None:
        if not self.overview_shown:
            super().action_help()
            return
        self.push_screen(Help("Fleet overview", [
            ("Enter", "open the highlighted controller's screens"), ("/", "filter the list"),
            ("Escape", "empty the filter"), ("0 / Escape", "from a controller: back here"),
            ("ctrl+p", "commands"), ("q", "quit")]))

    # ------------------------------------------------------------------ arming: one at a time
    @work(group="operator", exit_on_error=False)
    async def arm(self, kind: str) -> None:
        if self.client is None or self.overview_shown or self.fleet is None:
            return
        if self._perm(kind):
            self.session.actions.arm(kind, False)
        else:
            what = ("variable, network-input and file writes" if kind == "writes"
                    else "alarm reset, hold, servo, cycle, job select and start, pendant message")
            others = [(m, w) for m, w in self.fleet.armed() if m.session is not self.session]
            text = (f"This allows {what} on {self.controller_name} ({self.address_label}) only.\n"
                    + ARMED_WORDS[kind])
            if others:
                text += ("\n\nOne controller at a time: this disarms "
                         + ", ".join(f"{w.lower().replace('+', ' and ')} on {m.name}" for m, w in others) + ".")
            if not await self.push_screen_wait(Confirm(f"Arm {kind} on {self.controller_name}?", Text(text),
                                                       f"Arm {kind}")):
                return
            for member, _ in others:
                for k in ("writes", "control"):
                    if member.session.actions.armed(k):
                        member.session.actions.arm(k, False)
            self.session.actions.arm(kind, True)
        self.bar.change(writes=self._perm("writes"), control=self._perm("control"))
        self._dirty = True

    # ------------------------------------------------------------------ command palette
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        if not self.overview_shown:
            yield from super().get_system_commands(screen)
            yield SystemCommand("Back to the fleet overview (0)", "Every controller on one screen",
                                self.action_fleet)
            return
        yield from App.get_system_commands(self, screen)
        for member in self.fleet.members if self.fleet is not None else ():
            yield SystemCommand(f"Open {member.name}", f"{member.name}'s screens ({member.settings.host})",
                                functools.partial(self._open_later, member.name))

    def _open_later(self, name: str) -> None:
        self.call_later(self.open_controller, name)
