"""HsesApp: the pendant monitor, a thin shell over one ``ControllerSession`` (hses_tui/session/).

The session owns the client, the poll loop, the latest data with its ages, the link state, the
audit trail and the operator's actions. Here: the layout, the session's start and end, and what
screens see of it. The rest is one piece per idea, mixed in and typed against shell.AppShell:
updates.py (the session's updates on screen), navigation.py (screens, focus, poll rate keys),
palette.py (ctrl+p), operator.py and file_flows.py (the dialogs before the operator's actions).
The screens live in ``screens/`` (typed against shell.Shell, never importing this module).
"""

from __future__ import annotations

import asyncio
import signal
from pathlib import Path
from typing import Any

from textual import work
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.css.query import NoMatches
from textual.widgets import TabbedContent

from hses_tui.client import HSESClient
from hses_tui.session import Clock, ControllerSession, Event

from .context import ScreenContext
from .file_flows import FileFlows
from .operator import OperatorFlows
from .updates import ScreenUpdates
from .values import same_value, show_value
from .panels import PANELS
from .panes import ScreenPane, ScreenPanes
from .navigation import Navigation
from .palette import Palette
from .screens.base import Panel
from .widgets.status_bar import StatusBar
from .widgets.keys_bar import KeysBar


class HsesApp(OperatorFlows, FileFlows, ScreenUpdates, Navigation, Palette, App[int]):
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
        # Only the shown screen is built now; another when first shown (panes.py). Dimmed from the
        # start (nothing read yet, as the first tick would say): styled once, not twice.
        yield ScreenPanes(PANELS, initial=PANELS[0].SCREEN_ID, id="panes", classes="-stale")
        yield KeysBar(id="keys")

    def _screen_pane(self, screen_id: str) -> ScreenPane:
        pane = self.query_one("#panes", ScreenPanes).screen_pane(screen_id)
        if pane is None:
            raise NoMatches(f"no screen {screen_id!r}")
        return pane

    def panel(self, screen_id: str) -> Panel:
        """The screen ``screen_id``, once built and told the latest (panes.py); NoMatches before:
        what would paint on it is dropped, it paints the session's latest when built."""
        pane = self._screen_pane(screen_id)
        if not pane.ready or pane.panel is None:
            raise NoMatches(f"the {screen_id} screen is not built yet")
        return pane.panel

    def built(self, screen_id: str) -> Panel | None:
        """The screen ``screen_id`` if it is built (see ``panel``), else None."""
        try:
            return self.panel(screen_id)
        except NoMatches:
            return None

    def built_panels(self) -> list[Panel]:
        """The screens built so far (the others are told the latest when they are built)."""
        return [p for p in (self.built(panel.SCREEN_ID) for panel in PANELS) if p is not None]

    async def ready_panel(self, screen_id: str) -> Panel:
        """The screen ``screen_id``, built now if it was not (shown or not): for a flow that needs
        it (the palette's export, an upload). NoMatches during shutdown (the DOM is gone)."""
        pane = self._screen_pane(screen_id)
        pane.build()
        if not await pane.mounted():
            raise NoMatches(f"the {screen_id} screen went away while it was built")
        if not pane.caught_up and pane.panel is not None:
            pane.caught_up = True
            self._catch_up(pane.panel)
        return self.panel(screen_id)

    def with_panel(self, screen_id: str, then: Any) -> None:
        """``then(panel)`` once the screen ``screen_id`` is built (at once when it is): the
        palette's commands that act on a screen not shown yet."""
        async def when_built() -> None:
            then(await self.ready_panel(screen_id))

        self.run_worker(when_built(), group=f"{screen_id} built", exit_on_error=False)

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

    # ------------------------------------------------------------------ seams (tui/fleet.py, tui/replay.py)
    def show_session(self, session: ControllerSession, settings: Any, name: str, client: HSESClient | None) -> None:
        """Show another controller's session from now on (a fleet's member): its client, settings
        and name. Call ``forget_screens`` first, while the previous session is still shown."""
        self.session, self.settings, self.controller_name, self._given_client = session, settings, name, client

    def forget_screens(self) -> None:
        """The shown session stops reading the screens' parts, and nothing read for them before
        is painted: the screens are about to show another session, or none."""
        for key in self._registered:
            self.session.unregister(key)
        self._pending, self._registered, self._owner = {}, set(), {}

    @property
    def busy(self) -> str:
        """The operator action in progress (a write, a transfer...), or "" when there is none."""
        return self._busy

    def poll_now(self) -> None:
        """Read again now (a page changed, a value was written)."""
        self.session.poll_now()

    # ------------------------------------------------------------------ log
    def log_event(self, kind: str, text: str) -> None:
        """Add a line to the session's log, shown on the Log screen (time from the app's clock)."""
        self.session.log(kind, text)
