"""The command palette (ctrl+p): the screens, the poll interval, the names, arming, the
operator's actions, each by its name; and the palette's screenshot. Mixed into HsesApp."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Iterable

from textual.app import SystemCommand
from textual.screen import Screen

from .panels import PANELS

if TYPE_CHECKING:
    from .shell import AppShell


class Palette:
    """What the palette offers for one controller (a fleet adds its own: tui/fleet.py)."""

    def get_system_commands(self: "AppShell", screen: Screen) -> Iterable[SystemCommand]:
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
        yield SystemCommand("Export the alarm history (CSV)", "Alarms screen: the history as it shows it "
                            "(category, filter), into the download folder",
                            lambda: self.with_panel("alarms", lambda p: p.action_export()))
        yield SystemCommand("Trends view", "Torque, speed override and watched values over time, with a time "
                            "axis", lambda: self.with_panel("dashboard", lambda p: p.action_trends()))
        for kind, what in (("writes", "variable, network-input and file writes"),
                           ("control", "alarm reset, hold, servo, cycle, job select/start, message")):
            armed = self._perm(kind)
            yield SystemCommand(f"{'Disarm' if armed else 'Arm'} {kind}",
                                f"{'Stop allowing' if armed else 'Allow (after a confirmation)'} {what}",
                                lambda k=kind: self.arm(k))
        yield SystemCommand("Download the selected file", "Files screen: save it to the download folder",
                            lambda: self.with_panel("files", lambda p: p.action_download()))
        yield SystemCommand("Upload a file", "Pick a local file and load it into the controller",
                            lambda: self.with_panel("files", lambda _: self.upload_file()))
        for name, title in (("reset", "Alarm reset"), ("cancel", "Error cancel"), ("hold", "HOLD on / off"),
                            ("servo", "Servo power on / off"), ("cycle", "Set cycle (STEP / 1 CYCLE / AUTO)"),
                            ("select", "Select job"), ("start", "Start job"), ("message", "Pendant message")):
            yield SystemCommand(title, "Control command (needs control armed; asks first)",
                                lambda n=name: self.action_control(n))

    def deliver_screenshot(self: "AppShell", filename: str | None = None, path: str | None = None,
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
