"""What every screen (panel) of the monitor has in common."""

from __future__ import annotations

from typing import Any, ClassVar

from textual.containers import Vertical

from ..shell import Shell


class Panel(Vertical):
    """One numbered screen. ``read`` runs inside the poll loop while the screen is visible (it
    must only read the controller and its own settings, not touch widgets); ``show`` gets the
    result on the UI side. Screens that are not polled (files) return None from ``reader``."""

    SCREEN_ID: ClassVar[str] = ""
    TITLE: ClassVar[str] = ""
    POLLED: ClassVar[bool] = True
    can_focus = True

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

    def activated(self) -> None:
        """The operator switched to this screen."""

    def focus_main(self) -> None:
        """Give the keyboard to the screen's main widget."""
        self.focus()
