"""The screens are built the first time they are shown (hses_tui/tui/panes.py): the start builds
one, the tab line stays whole, and a screen built late shows what the session knows at once."""

from __future__ import annotations

from textual.widgets import Input

from hses_tui.sim import SimConfig
from hses_tui.tui.panels import PANELS
from hses_tui.tui.screens.base import Panel
from hses_tui.tui.screens.picker import FilePicker
from test_tui_palette_and_audit import run_command
from tui_helpers import monitor

#: The tab line at 80x24, as the app drew it when it built every screen at start (before panes.py).
TAB_LINE = " 1 Dashboard  2 Alarms  3 I/O  4 Variables  5 Files  6 System  7 Log"


def tab_lines(text: str) -> list[str]:
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if "1 Dashboard" in line)
    return lines[at:at + 2]  # the titles and the line under them (the active one's mark)


async def test_the_start_builds_the_shown_screen_only_and_the_tab_line_is_whole(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        app = mon.app
        assert [p.SCREEN_ID for p in app.query(Panel)] == ["dashboard"]  # 7 before panes.py
        titles, mark = tab_lines(mon.text())
        assert titles == TAB_LINE
        assert mark.startswith("╸━━━━━━━━━━━╺") and len(mark) == 80  # under "1 Dashboard"
        await mon.show("log")
        assert sorted(p.SCREEN_ID for p in app.query(Panel)) == ["dashboard", "log"]
        await mon.until(lambda: tab_lines(mon.text())[0] == TAB_LINE, message="the tab line changed")
        for panel in PANELS:  # every screen is there to go to, whichever is built
            await mon.show(panel.SCREEN_ID)
        assert len(app.query(Panel)) == len(PANELS)


def below_tabs(text: str) -> str:
    """The screen under the tab line (the status bar above it names the newest alarm anyway)."""
    lines = text.splitlines()
    return "\n".join(lines[next(i for i, line in enumerate(lines) if "1 Dashboard" in line) + 2:])


def raised_alarm(sim) -> None:
    sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=1)


async def test_a_screen_first_shown_after_its_data_arrived_shows_it_at_once(tmp_path):
    async with monitor(tmp_path, SimConfig(motion=False, model="fs100"), prepare=raised_alarm) as mon:
        app = mon.app
        await mon.until(lambda: app.alarms and app.info is not None, message="the alarm was never read")
        await mon.press("space")  # paused: nothing is read any more, what shows is what was known
        await mon.until(lambda: app.poller.paused)
        assert app.built("alarms") is None
        await mon.show("alarms")  # built now, after the alarm was read
        await mon.until(lambda: "OUT OF RANGE (ABSO DATA)" in below_tabs(mon.text()),  # the bar says it too
                        message="the Alarms screen built late did not show the alarm the session had")
        await mon.show("io")  # the controller's model (its I/O table, §8) reached the I/O screen too
        jump = app.panel("io").query_one("#io-jump", Input)
        await mon.until(lambda: jump.placeholder == "jump: #82015 / 2501",
                        message="the I/O screen built late kept the YRC1000 table on an FS100")


async def test_the_palettes_commands_reach_screens_not_built_yet(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        app = mon.app
        await run_command(mon, "Export the alarm history")  # the Alarms screen, never shown: its history was never read
        await mon.until(lambda: any(n.startswith("Nothing to export yet") for n in mon.notes()),
                        message="the export from the palette said nothing")
        assert app.active_id == "dashboard"
        await mon.press("ctrl+p")
        await mon.type("Upload a file")
        await mon.until(lambda: "Upload a file" in mon.text())
        await mon.press("enter")  # the Files screen, never shown: the upload's picker opens
        await mon.until(lambda: isinstance(app.screen, FilePicker), message="the upload did not start")
        await mon.press("escape")
        await mon.until(lambda: not isinstance(app.screen, FilePicker))
