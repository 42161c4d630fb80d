"""What every screen (panel) of the monitor has in common."""

from __future__ import annotations

from typing import Any, ClassVar

from textual.binding import Binding
from textual.containers import Vertical

from ..shell import Shell


class Panel(Vertical):
    """One numbered screen. ``read`` runs inside the poll loop while the screen is visible (it
    must only read the controller and its own settings, not touch widgets); ``show`` gets the
    result on the UI side. Screens that are not polled (files) return None from ``reader``.

    A screen may read in several parts, each with its own age (``reads``: the session's name of
    the part -> its read; results come to ``show_read``). ``PARTS`` names the widget each part
    fills (dimmed while that part is stale; "" = the whole screen) and, in ``PART_NAMES``, how
    its header names it."""

    SCREEN_ID: ClassVar[str] = ""
    TITLE: ClassVar[str] = ""
    POLLED: ClassVar[bool] = True
    PARTS: ClassVar[dict[str, str]] = {}
    #: A part whose read brings data only every so many seconds (None between): its cadence, so
    #: its age stays its last read's and it goes STALE only that much later (session.register).
    EVERY: ClassVar[dict[str, float]] = {}
    can_focus = True
    #: Every screen: pin the value under the cursor to the Dashboard's watch list (screens/overview.py).
    BINDINGS = [Binding("w", "watch", "Watch (pin to the Dashboard)", show=False)]

    def watch_target(self) -> Any:
        """The variable, I/O byte or signal under the cursor (an Address or Signal), or None: then
        ``w`` asks which one."""
        return None

    def action_watch(self) -> None:
        from .overview import add_to_watch

        add_to_watch(self)

    def reads(self) -> dict[str, Any]:
        """The session's name of each part this screen reads -> its read (none when not polled)."""
        return {self.SCREEN_ID: self.read} if self.POLLED else {}

    def parts(self) -> dict[str, str]:
        """Every part whose freshness this screen shows -> the widget it fills ("" = all of it)."""
        return dict(self.PARTS) if self.PARTS else {key: "" for key in self.reads()}

    def show_read(self, key: str, data: Any) -> None:
        """The result of the part ``key``; one-part screens get it in ``show``."""
        self.show(data)

    def show_freshness(self, notes: dict[str, str]) -> None:
        """``notes``: part -> "" when fresh, else "STALE 12 s: ..."; the stale parts dim."""
        dim: dict[str, bool] = {}
        for key, selector in self.parts().items():
            dim[selector] = dim.get(selector, False) or bool(notes.get(key))
        for selector, stale in dim.items():
            for widget in self._part_widgets(selector):
                widget.set_class(stale, "-stale-part")

    def _part_widgets(self, selector: str) -> list[Any]:
        """The widgets ``selector`` names (ids composed once), looked up once: this runs several
        times a second, and each query walks the screen's whole tree (bench 5)."""
        if not selector:
            return [self]
        found = self.__dict__.setdefault("_part_targets", {})
        if selector not in found:
            widgets = list(self.query(selector))
            if not widgets:
                return widgets  # not composed yet: looked up again next time
            found[selector] = widgets
        return found[selector]

    @property
    def hses(self) -> Shell:
        """The app, as far as a screen may use it (tui/shell.py), without importing app.py."""
        return self.app  # type: ignore[return-value]

    def reader(self):  # -> ScreenRead | None
        return self.read if self.POLLED else None

    async def read(self, client: Any) -> Any:
        return None

    def show(self, data: Any) -> None:
        """Display what ``read`` returned."""

    def on_status(self, status: Any) -> None:
        """A new status arrived (every round)."""

    def on_detected(self, info: Any) -> None:
        """Model detection finished."""

    def on_names(self, names: Any) -> None:
        """The controller's names (hses_tui.context.Names) arrived or changed (tui/context.py)."""

    def activated(self) -> None:
        """The operator switched to this screen."""

    def focus_main(self) -> None:
        """Give the keyboard to the screen's main widget."""
        self.focus()
