"""What an operator found wrong when trying the app (the tryout), pinned by pilot tests."""

from __future__ import annotations

from test_record import record_a_job_with_an_alarm
from test_tui_replay import Replay, focused_in, settings

from hses_tui.record import Recording
from hses_tui.tui.replay import ReplayApp
from tui_helpers import monitor


async def test_leaving_an_empty_files_screen_for_system_stays_on_system(tmp_path):
    # A controller with no files: the Files screen shows an empty list. Pressing 6 went to System
    # and straight back to Files (the focus, moved to a focusable box of the hidden Files pane,
    # switched the tabs back); the screen could not be left for System.
    async with monitor(tmp_path, prepare=lambda sim: sim.state.files.clear()) as mon:
        app = mon.app
        await mon.show("files")
        await mon.until(lambda: app.panel("files").loaded and "0 file(s)" in mon.text())
        await mon.press("6")
        await mon.until(lambda: app.active_id == "system" and focused_in(app, "system"),
                        message="System was not kept")
        await mon.press("5", "6")  # and again, once the list is known to be empty
        await mon.until(lambda: app.active_id == "system" and focused_in(app, "system"),
                        message="System was not kept the second time")


async def test_a_replay_leaves_its_empty_files_screen_for_system(tmp_path):
    # A replay has no controller, so its Files screen is always empty: the same bounce.
    path = tmp_path / "cell3.hsesrec"
    await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY", "LINE  1 "))
        await r.press("5")
        await r.until(lambda: app.active_id == "files" and focused_in(app, "files"))
        await r.press("6")
        await r.until(lambda: app.active_id == "system" and focused_in(app, "system"),
                      "System was not kept")
