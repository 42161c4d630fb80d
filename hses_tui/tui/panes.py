"""The numbered screens' tabs, each screen built the first time it is shown.

Every pilot test and every start over SSH paid for all seven screens at start (their widgets,
Textual's stylesheet applied over each of them), though one is shown. Here the tab line is
composed whole (the seven titles, as before) and only the shown pane gets its panel; another pane
gets its own when it first becomes the active one (a key, a tab click, the palette, a fleet's
Enter, a replay: they all set ``TabbedContent.active``) or when a flow needs it
(``HsesApp.ready_panel``). Chosen from Textual 8.2.8's source: ``TabbedContent.add_pane`` would
add the tab as well (the tab line must stay whole from the start), and ``textual.lazy.Lazy``
mounts after the first refresh whether shown or not (all seven again, a frame later).

A panel is *ready* once it is mounted and has been told what the session already knows
(updates.py ``_catch_up``): until then nothing paints on it, and it paints the latest at once.
"""

from __future__ import annotations

import asyncio
from typing import Any

from textual.widget import AwaitMount
from textual.widgets import Static, TabbedContent, TabPane

from .screens.base import Panel


class ScreenPane(TabPane):
    """One numbered screen's pane; its panel (and freshness line) is built by ``build``, or at
    compose when it is the pane shown first (``built``)."""

    def __init__(self, number: int, panel_class: type[Panel], built: bool = False) -> None:
        super().__init__(f"{number} {panel_class.TITLE}", id=panel_class.SCREEN_ID)
        self.panel_class = panel_class
        self.panel: Panel | None = None
        self.mounting: AwaitMount | None = None  # the mount under way or done (``build``)
        self.caught_up = built  # composed with the app: nothing known yet to tell it
        if built:
            self.panel = panel_class(id=f"{panel_class.SCREEN_ID}-panel")

    def _parts(self) -> tuple[Static, Panel]:
        screen_id = self.panel_class.SCREEN_ID
        if self.panel is None:
            self.panel = self.panel_class(id=f"{screen_id}-panel")
        return Static("", id=f"{screen_id}-freshness", classes="freshness"), self.panel

    def compose(self) -> Any:
        if self.caught_up:
            yield from self._parts()

    def build(self) -> AwaitMount | None:
        """Mount the panel now if it is not there yet (the awaitable of that mount; None when it
        was composed with the pane)."""
        if self.panel is None and self.mounting is None:
            self.mounting = self.mount(*self._parts())
        return self.mounting

    async def mounted(self) -> bool:
        """Wait until the panel (built by ``build``, or composed with the pane) is mounted: True;
        False if it went away first (the app closing, the screens rebuilt), which a bare wait on
        the mount (``AwaitMount``) would never see: a widget removed before it started never says
        it is mounted."""
        panel = self.panel
        if panel is None:
            return False
        if panel.is_mounted:
            return True
        waiting = asyncio.ensure_future(panel._mounted_event.wait())  # what AwaitMount waits on
        try:
            while not waiting.done():
                if not self.is_attached or panel._closing or panel._closed:
                    return False
                await asyncio.wait({waiting}, timeout=0.05)
            return True
        finally:
            waiting.cancel()

    @property
    def ready(self) -> bool:
        """Mounted and told the session's latest: screens may paint on it."""
        return self.panel is not None and self.caught_up and self.panel.is_mounted


class ScreenPanes(TabbedContent):
    """The tabs of the numbered screens (``panels``, in key order): the shown one is built first."""

    def __init__(self, panels: tuple[type[Panel], ...], initial: str, **kwargs: Any) -> None:
        super().__init__(initial=initial, **kwargs)
        self._panes = {p.SCREEN_ID: ScreenPane(n, p, built=p.SCREEN_ID == initial)
                       for n, p in enumerate(panels, 1)}
        for pane in self._panes.values():
            self.compose_add_child(pane)  # as ``with TabbedContent(): yield TabPane(...)`` does

    def screen_pane(self, screen_id: str) -> ScreenPane | None:
        return self._panes.get(screen_id)

    def _watch_active(self, active: str) -> None:
        # Every way of showing a pane sets ``active`` (Textual's TabbedContent): its panel is
        # mounted before the switch, so the pane is never shown without it for a frame.
        pane = self._panes.get(active)
        if pane is not None and pane.is_attached:
            pane.build()
        super()._watch_active(active)
