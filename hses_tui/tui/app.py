"""HsesApp: the pendant monitor, a thin shell over one ``ControllerSession`` (hses_tui/session/).

The session owns the client, the poll loop, the latest data with its ages, the link state, the
audit trail and the operator's actions; the app lays out the screens, navigates, offers the
palette and turns the session's updates into coalescing messages. The dialogs around the
operator's actions live in ``operator.py``, the screens in ``screens/`` (typed against shell.py).
"""

from __future__ import annotations

import asyncio
import functools
import signal
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterable

from rich.text import Text

from textual import on, work
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding
from textual.css.query import NoMatches
from textual.screen import Screen
from textual.widgets import Static, TabbedContent, TabPane

from hses_tui.client import HSESClient
from hses_tui.session import (ALARM_HISTORY, INTERVALS, AlarmsRead, Clock, ControllerSession, Detected, Event, LinkChanged as
                              LinkUpdate, PanelRead, Problem, ReadFailed, StatusRead, Update)

from .messages import (AlarmsUpdated, ControllerDetected, LinkChanged, PanelFailed, PollProblem, ScreenData,
                       StatusUpdated)
from .context import ScreenContext
from .operator import OperatorFlows
from .values import same_value, show_value
from .screens.alarms import Alarms
from .screens.base import Panel
from .screens.dashboard import Dashboard
from .screens.files import Files
from .screens.help import Help
from .screens.io import IOScreen
from .screens.log import EventLog
from .screens.system import System
from .screens.variables import Variables
from .widgets.status_bar import StatusBar
from .widgets.keys_bar import KeysBar

def _while_shown(handler: Callable[..., None]) -> Callable[..., None]:
    """Poll results that arrive while the app is shutting down (widgets gone) are dropped."""

    @functools.wraps(handler)
    def wrapper(self: "HsesApp", *args: Any) -> None:
        try:
            handler(self, *args)
        except NoMatches:
            pass

    return wrapper


PANELS: tuple[type[Panel], ...] = (Dashboard, Alarms, IOScreen, Variables, Files, System, EventLog)


def _terminal_present() -> bool:
    try:
        return sys.stdin is not None and sys.stdin.isatty()
    except (ValueError, OSError):  # closed
        return False


#: Screen repaints per second at most (the poll rate may be higher).
UI_RATE = 5.0


#: How a screen's header names its parts when several are stale.
PART_NAMES = {"status": "Status", "job": "Job", "positions": "Positions", "torque": "Torque",
              "alarms": "Active alarms", ALARM_HISTORY: "History", "watch": "Watch list"}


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


class HsesApp(OperatorFlows, App[int]):
    """The pendant monitor for one controller.

    ``client``: an open-able ``HSESClient`` to use (tests); None = build one from ``settings``
    (or, with ``settings.demo``, start the simulator in-process and connect to it).
    ``clock``: time source (a FixedClock makes screens deterministic). ``sim_config``: the
    simulator configuration for demo mode (default: the demo preset).
    """

    CSS_PATH = "app.tcss"
    TITLE = "hses-tui"
    BINDINGS = [
        *(Binding(str(n), f"show('{p.SCREEN_ID}')", p.TITLE, show=False) for n, p in enumerate(PANELS, 1)),
        Binding("space", "pause", "Pause"),
        Binding("plus,equals_sign", "faster", "Rate", key_display="+/-"),
        Binding("minus", "slower", "Slower", show=False),
        Binding("question_mark,f1", "help", "Keys", key_display="?"),
        Binding("q", "quit", "Quit", show=False),
        Binding("escape", "cancel_transfer", "Cancel transfer", show=False),
        # HOLD from every screen, not the Dashboard's only (issue 10 item 5: always at hand).
        Binding("h", "control('hold')", "Hold", show=False),
    ]

    def __init__(self, settings: Any, client: HSESClient | None = None, clock: Clock | None = None,
                 sim_config: Any = None, handle_signals: bool = False) -> None:
        super().__init__()
        self.settings = settings
        self.clock = clock or Clock()
        self._given_client: HSESClient | None = client
        self._own_client = client is None
        self.sim_config = sim_config
        self.sim: Any = None
        self._sim_server: Any = None
        self.handle_signals = handle_signals
        self.animation_level = "none"  # SSH friendly: nothing animates
        self.controller_name = settings.name or settings.host or ("demo" if settings.demo else "")
        self.session = ControllerSession(self.controller_name, clock=self.clock, interval=float(settings.interval),
                                         log_dir=Path(settings.log_dir))
        self.session.actions.same, self.session.actions.show = same_value, show_value
        self.session.subscribe(self._session_update)
        self.context = ScreenContext(self)  # the controller's names and the executing job (tui/context.py)
        self.session.subscribe(self.context.on_update)
        self.download_dir = Path(settings.download_dir)
        self._registered: set[str] = set()  # the session's names of the visible screen's reads
        self._owner: dict[str, str] = {}  # the screen each read belongs to
        self._pending: dict[str, Any] = {}
        self._paint_timer: Any = None
        self._next_paint = 0.0
        self._theme_problem = ""
        if settings.theme:
            try:
                self.theme = settings.theme
            except Exception:  # an unknown theme name must not stop the monitor
                self._theme_problem = f"unknown theme {settings.theme!r}"

    # ------------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        yield StatusBar(id="status-bar")
        with TabbedContent(id="panes", initial=PANELS[0].SCREEN_ID):
            for n, panel in enumerate(PANELS, 1):
                with TabPane(f"{n} {panel.TITLE}", id=panel.SCREEN_ID):
                    yield Static("", id=f"{panel.SCREEN_ID}-freshness", classes="freshness")
                    yield panel(id=f"{panel.SCREEN_ID}-panel")
        yield KeysBar(id="keys")

    def panel(self, screen_id: str) -> Panel:
        return self.query_one(f"#{screen_id}-panel", Panel)

    @property
    def active_id(self) -> str:
        return self.query_one("#panes", TabbedContent).active or PANELS[0].SCREEN_ID

    @property
    def bar(self) -> StatusBar:
        return self.query_one("#status-bar", StatusBar)

    async def on_mount(self) -> None:
        self.bar.change(name=self.controller_name, interval_s=self._interval,
                        writes=self._perm("writes"), control=self._perm("control"))
        self.set_interval(1.0, self._tick)  # data age / stale: a timer, never I/O
        if self._theme_problem:
            self.log_event("app", f"{self._theme_problem}; using {self.theme}")
        if self.handle_signals:
            loop = asyncio.get_running_loop()
            for sig in (signal.SIGHUP, signal.SIGTERM):
                try:
                    loop.add_signal_handler(sig, self._terminal_gone)
                except (NotImplementedError, RuntimeError, ValueError):
                    pass
        self.call_after_refresh(self._focus_panel, self.active_id)
        self._start()

    # ------------------------------------------------------------------ the session, as screens see it
    @property
    def client(self) -> HSESClient | None:
        return self.session.client or self._given_client

    @property
    def poller(self) -> Any:
        return self.session.poller

    @property
    def status(self) -> Any:
        return self.session.status

    @property
    def info(self) -> Any:
        return self.session.info

    @property
    def alarms(self) -> list[Any]:
        return self.session.alarms

    @property
    def events(self) -> list[Event]:
        return self.session.events

    @property
    def audit(self) -> Any:
        return self.session.audit

    @property
    def _busy(self) -> str:
        """Something in progress (any kind of work), or ""."""
        return self.session.slots.any

    @property
    def _interval(self) -> float:
        return self.session.interval

    @property
    def _paused(self) -> bool:
        return self.session.paused

    @work(group="connect", exit_on_error=False)
    async def _start(self) -> None:
        client = self._given_client
        try:
            if client is None:
                client = self._given_client = await self._make_client()
            await client.open()
        except Exception as error:  # a bad host name, a port in use: say so and keep running
            from .words import explain

            if isinstance(error, OSError):
                text = (f"cannot open the connection to {self.settings.host or 'the simulator'}: "
                        f"{error.strerror or error}. Check the address (--host) and restart.")
            else:
                text = explain(error, "cannot open the connection")
            self.bar.change(problem=text)
            self.log_event("link", text)
            return
        self.session.address = self.address_label
        self.session.connect(client)
        from .recording import start_recording  # --record FILE: the session's rounds into FILE
        self._recording = start_recording(self)
        self.bar.change(address=self.address_label, writes=self._perm("writes"),
                        control=self._perm("control"))
        self._register_visible()
        self._poll_loop()
        self.context.start()  # the name files, over the file port (the robot port never waits)

    async def _make_client(self) -> HSESClient:
        settings = self.settings
        if settings.demo:
            from .demo import start_demo

            self.sim, self._sim_server, robot_port, file_port = await start_demo(self.sim_config)
            config = settings.client_config(host="127.0.0.1", robot_port=robot_port, file_port=file_port)
        else:
            config = settings.client_config()
        return HSESClient(config, permissions=settings.permissions())

    @work(exclusive=True, group="poller", exit_on_error=False)
    async def _poll_loop(self) -> None:
        await self.session.run()

    async def on_unmount(self) -> None:
        self.workers.cancel_group(self, "poller")
        if getattr(self, "_recording", None) is not None:
            self._recording.close()
        if self.client is not None and self._own_client:
            try:
                await self.client.close()
            except Exception:
                pass
        if self._sim_server is not None:
            from .demo import stop_demo

            await stop_demo(self._sim_server)

    def _terminal_gone(self) -> None:
        """SIGHUP (the SSH session went away) or SIGTERM: stop cleanly; transfers leave no partial file."""
        self.workers.cancel_all()
        self.exit(0)

    @property
    def address_label(self) -> str:
        """Where the controller is, for the status bar, confirmations and the log."""
        if self.settings.demo:
            return "in-process simulator"
        return self.client.address if self.client is not None else self.settings.host

    def _perm(self, kind: str) -> bool:
        if self.client is not None:
            return bool(getattr(self.client.permissions, kind))
        return bool(self.settings.allow_writes if kind == "writes" else self.settings.allow_control)

    def _register_visible(self) -> None:
        """The session reads what the visible screen shows (and stops reading what it left)."""
        try:
            screen_id = self.active_id
            reads = self.panel(screen_id).reads()
        except Exception:  # during shutdown the DOM may be gone
            return
        for key in self._registered - reads.keys():
            self.session.unregister(key)
        for key, read in reads.items():
            self._owner[key] = screen_id
            self.session.register(key, read)
        self._registered = set(reads)

    @property
    def busy(self) -> str:
        """The operator action in progress (a write, a transfer...), or "" when there is none."""
        return self._busy

    def poll_now(self) -> None:
        """Read again now (a page changed, a value was written)."""
        self.session.poll_now()

    # ------------------------------------------------------------------ session updates -> messages
    def _session_update(self, update: Update) -> None:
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
            try:
                self.panel("log").add(update)
            except Exception:  # before compose / after unmount
                pass

    @on(StatusUpdated)
    @_while_shown
    def _status_updated(self, message: StatusUpdated) -> None:
        # The round trip of the last single attempt, as the README says; retries are counted
        # apart ("3 retries in the last minute"), never folded into the figure (issue 10 item 3).
        rtt = message.rtt_ms
        self.bar.change(status=message.status, rtt_ms=round(rtt) if rtt is not None else None,
                        retries=self.session.retries_last_minute(), problem="")
        self._tick()
        self.panel("dashboard").on_status(message.status)

    @on(ControllerDetected)
    @_while_shown
    def _detected(self, message: ControllerDetected) -> None:
        info = message.info
        self.bar.change(model=getattr(info, "family", "") if getattr(info, "family", "?") != "?" else "",
                        version=str(getattr(info, "software_version", "")))
        for panel in self.query(Panel):
            panel.on_detected(info)

    @on(AlarmsUpdated)
    @_while_shown
    def _alarms_updated(self, message: AlarmsUpdated) -> None:
        if self.session.new_alarms:
            self.panel("alarms").activated()  # a new alarm is also a new history entry: re-read it
        self.panel("alarms").show_active(self.alarms)
        self.panel("dashboard").show_alarms(self.alarms)  # alarms first (screens/overview.py)
        from .widgets.alarm_banner import headline, newest

        latest = newest(self.alarms)
        self.bar.change(alarm_text=headline(latest) if latest is not None else "")

    @on(PanelFailed)
    @_while_shown
    def _panel_failed(self, message: PanelFailed) -> None:
        self._tick()

    @on(ScreenData)
    def _screen_data(self, message: ScreenData) -> None:
        # Paint at most UI_RATE times a second whatever the poll rate: the newest data wins
        # (guides/textual.md §3.5: fewer repaints = less CPU and fewer bytes over SSH).
        self._pending[(message.screen_id, message.key)] = message.data
        if self._paint_timer is None:
            delay = self._next_paint - time.monotonic()
            if delay > 0.001:
                self._paint_timer = self.set_timer(delay, self._paint_screen_data)
            else:
                self._paint_timer = True
                self.call_later(self._paint_screen_data)

    def _paint_screen_data(self) -> None:
        self._paint_timer = None
        self._next_paint = time.monotonic() + 1.0 / UI_RATE
        pending, self._pending = self._pending, {}
        for (screen_id, key), data in pending.items():
            try:
                panel = self.panel(screen_id)
            except NoMatches:
                continue
            panel.show_read(key, data)
        self._show_freshness()

    @on(LinkChanged)
    @_while_shown
    def _link_changed(self, message: LinkChanged) -> None:
        self.bar.change(link=message.state)
        self._tick()

    @on(PollProblem)
    @_while_shown
    def _poll_problem(self, message: PollProblem) -> None:
        self.bar.change(problem=message.text)

    @_while_shown
    def _tick(self) -> None:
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
        # The bar's STALE goes by that age (a part whose last read failed dims and says so at
        # once, in its own header; one lost read on a lossy link does not blink the whole bar).
        stale = offline or age is None or age > session.stale_after
        self.bar.change(age_s=age, stale=stale, paused=self._paused, interval_s=self._interval,
                        retries=session.retries_last_minute())
        self.query_one("#panes", TabbedContent).set_class(status_stale, "-stale")
        self._show_freshness()
        self.context.tick()

    def _visible_parts(self) -> list[str]:
        try:
            return list(self.panel(self.active_id).parts())
        except NoMatches:
            return []

    @_while_shown
    def _show_freshness(self) -> None:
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

    # ------------------------------------------------------------------ navigation and keys
    def action_show(self, screen_id: str) -> None:
        self.query_one("#panes", TabbedContent).active = screen_id

    @on(TabbedContent.TabActivated)
    def _tab_activated(self, event: TabbedContent.TabActivated) -> None:
        screen_id = event.pane.id or ""
        try:
            panel = self.panel(screen_id)
        except Exception:
            return
        panel.activated()
        self.call_after_refresh(self._focus_panel, screen_id)
        self._register_visible()
        self.poll_now()

    def _focus_panel(self, screen_id: str) -> None:
        # Only if still the visible one: focusing a widget in a hidden pane would switch tabs back.
        if self.active_id == screen_id:
            self.panel(screen_id).focus_main()

    def action_pause(self) -> None:
        self.session.pause(not self.session.paused)
        self._tick()
        self.notify("Polling paused: the values shown get older (space resumes)." if self._paused
                    else "Polling resumed.", timeout=3)

    def set_poll_interval(self, seconds: float) -> None:
        before = self._interval
        self.session.set_interval(seconds)
        self._tick()
        now = self._interval
        self.notify(f"Polling every {now:g} s" + (f" (was {before:g} s)." if now != before else
                    " already (the limit: 0.1 s .. 10 s)."), timeout=3)

    def action_faster(self) -> None:
        smaller = [i for i in INTERVALS if i < self._interval - 1e-9]
        self.set_poll_interval(smaller[-1] if smaller else INTERVALS[0])

    def action_slower(self) -> None:
        larger = [i for i in INTERVALS if i > self._interval + 1e-9]
        self.set_poll_interval(larger[0] if larger else INTERVALS[-1])

    @work(group="choose interval", exit_on_error=False)
    async def choose_interval(self) -> None:
        from .screens.choice import Choice

        choices = [(f"every {seconds:g} s", seconds) for seconds in INTERVALS]  # value order
        seconds = await self.push_screen_wait(Choice("Set poll interval", "How often the controller is read:",
                                                     choices, current=self._interval))
        if seconds is not None:
            self.set_poll_interval(seconds)

    def action_help(self) -> None:
        panel = self.panel(self.active_id)
        keys = []
        for binding in panel.BINDINGS:
            key, _action, description = (binding if isinstance(binding, tuple)
                                         else (binding.key_display or binding.key, None, binding.description))
            keys.append((key, description))
        keys.append(("w", "Watch: pin the value under the cursor to the Dashboard (asks which when none)"))
        keys.append(("Esc", "Cancel the file transfer under way (nothing partial is kept)"))
        self.push_screen(Help(f"{panel.TITLE} screen", keys))

    def deliver_screenshot(self, filename: str | None = None, path: str | None = None,
                           time_format: str | None = None) -> str | None:
        """The palette's screenshot: its folder (the user's Downloads unless told) is made first;
        Textual's own only says "Failed to save screenshot" when the folder is missing."""
        import platformdirs

        folder = Path(path).expanduser() if path else platformdirs.user_downloads_path()
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            self.notify(f"No screenshot: the folder {folder} cannot be made ({error.strerror or error}).",
                        title="Screenshot", severity="error", markup=False)
            return None
        return super().deliver_screenshot(filename, str(folder), time_format)

    # ------------------------------------------------------------------ log
    def log_event(self, kind: str, text: str) -> None:
        """Add a line to the session's log, shown on the Log screen (time from the app's clock)."""
        self.session.log(kind, text)

    # ------------------------------------------------------------------ command palette
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        for n, panel in enumerate(PANELS, 1):
            yield SystemCommand(f"Go to {panel.TITLE} ({n})", f"Show the {panel.TITLE} screen",
                                lambda p=panel.SCREEN_ID: self.action_show(p))
        # One command, then a list in value order (the palette sorts names as text: 10 s before 2 s).
        yield SystemCommand("Set poll interval", f"How often the controller is read (now every {self._interval:g} s)",
                            self.choose_interval)
        yield SystemCommand("Reload the controller's names", "Download IONAME.DAT, EXIONAME.DAT, VARNAME.DAT again",
                            self.context.reload_names)
        yield SystemCommand("Pause / resume polling", "Stop or restart reading the controller",
                            self.action_pause)
        yield SystemCommand("Export the alarm history (CSV)", "Alarms screen: every category, newest first, "
                            "into the download folder", lambda: self.panel("alarms").action_export())
        yield SystemCommand("Trends view", "Torque, speed override and watched values over time, with a time "
                            "axis", lambda: self.panel("dashboard").action_trends())
        for kind, what in (("writes", "variable, network-input and file writes"),
                           ("control", "alarm reset, hold, servo, cycle, job select/start, message")):
            armed = self._perm(kind)
            yield SystemCommand(f"{'Disarm' if armed else 'Arm'} {kind}",
                                f"{'Stop allowing' if armed else 'Allow (after a confirmation)'} {what}",
                                lambda k=kind: self.arm(k))
        yield SystemCommand("Download the selected file", "Files screen: save it to the download folder",
                            lambda: self.panel("files").action_download())
        yield SystemCommand("Upload a file", "Pick a local file and load it into the controller",
                            self.upload_file)
        for name, title in (("reset", "Alarm reset"), ("cancel", "Error cancel"), ("hold", "HOLD on / off"),
                            ("servo", "Servo power on / off"), ("cycle", "Set cycle (STEP / 1 CYCLE / AUTO)"),
                            ("select", "Select job"), ("start", "Start job"), ("message", "Pendant message")):
            yield SystemCommand(title, "Control command (needs control armed; asks first)",
                                lambda n=name: self.action_control(n))
