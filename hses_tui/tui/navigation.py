"""Which screen is shown and what it reads: the number keys and tabs, the keyboard focus, the
poll rate keys (space, +/-, the palette's list) and ? for the visible screen's keys. Mixed into
HsesApp; a fleet (tui/fleet.py) and a replay (tui/replay.py) extend some of it."""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual import work
from textual.widgets import TabbedContent

from hses_tui.session import INTERVALS

from .screens.help import Help

if TYPE_CHECKING:
    from .shell import AppShell


class Navigation:
    """The screens' navigation and the poll rate keys (see the module's docstring)."""

    def action_show(self: "AppShell", screen_id: str) -> None:
        self.query_one("#panes", TabbedContent).active = screen_id

    async def on_tabbed_content_tab_activated(self: "AppShell", event: TabbedContent.TabActivated) -> None:
        screen_id = event.pane.id or ""
        try:
            panel = await self.ready_panel(screen_id)  # built the first time it is shown (panes.py)
        except Exception:  # not a screen's pane, or the app is closing
            return
        panel.activated()
        # Now, not after the next refresh: the pane is displayed already (panes.py), and a focus
        # that came after the screen was built and shown would take the keyboard back from
        # whatever the operator focused meanwhile.
        self._focus_panel(screen_id)
        self._register_visible()
        self.poll_now()

    def _focus_panel(self: "AppShell", screen_id: str) -> None:
        # Only if still the visible one: focusing a widget in a hidden pane would switch tabs back.
        panel = self.built(screen_id)
        if panel is not None and self.active_id == screen_id:
            panel.focus_main()

    def action_pause(self: "AppShell") -> None:
        self.session.pause(not self.session.paused)
        self._tick()
        self.notify("Polling paused: the values shown get older (space resumes)." if self._paused
                    else "Polling resumed.", timeout=3)

    def set_poll_interval(self: "AppShell", seconds: float) -> None:
        before = self._interval
        self.session.set_interval(seconds)
        self._tick()
        now = self._interval
        self.notify(f"Polling every {now:g} s" + (f" (was {before:g} s)." if now != before else
                    " already (the limit: 0.1 s .. 10 s)."), timeout=3)

    def action_faster(self: "AppShell") -> None:
        smaller = [i for i in INTERVALS if i < self._interval - 1e-9]
        self.set_poll_interval(smaller[-1] if smaller else INTERVALS[0])

    def action_slower(self: "AppShell") -> None:
        larger = [i for i in INTERVALS if i > self._interval + 1e-9]
        self.set_poll_interval(larger[0] if larger else INTERVALS[-1])

    @work(group="choose interval", exit_on_error=False)
    async def choose_interval(self: "AppShell") -> None:
        from .screens.choice import Choice

        choices = [(f"every {seconds:g} s", seconds) for seconds in INTERVALS]  # value order
        seconds = await self.push_screen_wait(Choice("Set poll interval", "How often the controller is read:",
                                                     choices, current=self._interval))
        if seconds is not None:
            self.set_poll_interval(seconds)

    def action_help(self: "AppShell") -> None:
        panel = self.built(self.active_id)
        if panel is None:
            return  # the screen just shown is being built (a few ms): ? again says its keys
        keys = []
        for binding in panel.BINDINGS:
            if not isinstance(binding, tuple) and binding.system:
                continue  # said by another key's line (PgUp with PgUp/PgDn)
            key, _action, description = (binding if isinstance(binding, tuple)
                                         else (binding.key_display or binding.key, None,
                                               binding.tooltip or binding.description))
            keys.append((key, description))
        keys.append(("w", "Watch: pin the value under the cursor to the Dashboard (asks which when none)"))
        keys.append(("Esc", "Cancel the file transfer under way (nothing partial is kept)"))
        self.push_screen(Help(f"{panel.TITLE} screen", keys))

    #: False while another view covers the screens (a fleet's overview): none of them is read.
    screens_shown = True

    def _register_visible(self: "AppShell") -> None:
        """The session reads what the visible screen shows (and stops reading what it left)."""
        if not self.screens_shown:
            return
        try:
            screen_id = self.active_id
            reads = self.panel(screen_id).reads()
        except Exception:  # during shutdown the DOM may be gone
            return
        for key in self._registered - reads.keys():
            self.session.unregister(key)
        every = self.panel(screen_id).EVERY
        for key, read in reads.items():
            self._owner[key] = screen_id
            self.session.register(key, read, every=every.get(key))
        self._registered = set(reads)
