"""What an operator found wrong when trying the app (the tryout), pinned by pilot tests."""

from __future__ import annotations

from test_record import record_a_job_with_an_alarm
from test_tui_replay import Replay, focused_in, settings

from hses_tui.record import Recording
from hses_tui.tui.replay import ReplayApp
from test_tui_palette_and_audit import run_command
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


async def _arm_dialog(mon, kind: str):
    from hses_tui.tui.screens.dialogs import Confirm

    await run_command(mon, f"Arm {kind}")
    return await mon.until(lambda: isinstance(mon.app.screen, Confirm) and mon.app.screen)


def _says_hold_goes_at_once(body: str) -> bool:
    flat = " ".join(body.split())
    return "HOLD goes out at once" in flat and "Each one still asks" not in flat


async def test_arming_control_says_hold_goes_out_without_a_dialog(tmp_path):
    # Armed, h holds at once (a stop needs no dialog, issue 10 item 5); the arming dialog said
    # "Each one still asks for confirmation", which is not what h then does.
    async with monitor(tmp_path) as mon:
        dialog = await _arm_dialog(mon, "control")
        assert _says_hold_goes_at_once(dialog.body.plain), dialog.body.plain
        await mon.press("escape")
        dialog = await _arm_dialog(mon, "writes")  # every write still asks first
        assert "Each one still asks for confirmation" in " ".join(dialog.body.plain.split())


async def test_arming_control_in_the_fleet_says_hold_goes_out_without_a_dialog(tmp_path):
    from hses_tui.sim import SimConfig
    from test_tui_fleet import fleet_monitor, open_controller, row

    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2) as (mon, _sims):
        await mon.until(lambda: "ONLINE" in row(mon, "cell-1"))
        await open_controller(mon, "cell-1")
        dialog = await _arm_dialog(mon, "control")
        assert _says_hold_goes_at_once(dialog.body.plain), dialog.body.plain


async def test_the_help_says_hold_goes_out_without_a_dialog(tmp_path):
    async with monitor(tmp_path, size=(100, 60)) as mon:
        await mon.press("question_mark")
        await mon.until(lambda: "Writes and control commands are off unless armed" in " ".join(mon.text().split()))
        assert "HOLD goes out at once" in " ".join(mon.text().split())


async def test_a_paint_that_comes_while_the_screens_are_taken_down_is_dropped(tmp_path):
    # Quitting (q) or the end of a test: the Dashboard's widgets go while a paint of the last
    # poll round is still queued; that paint raised NoMatches ('#job') and the app ended on a
    # traceback instead of quietly (seen once in five runs of a pilot test).
    from hses_tui.tui.messages import ScreenData

    async with monitor(tmp_path) as mon:
        app = mon.app
        await mon.until(lambda: "JOB   MASTER" in mon.text())
        job = next(m for m in reversed(mon.messages)
                   if isinstance(m, ScreenData) and m.screen_id == "dashboard" and m.key == "job")
        await app.panel("dashboard").query_one("#job").remove()  # as the shutdown takes it away
        app.post_message(ScreenData("dashboard", job.data, "job"))
        await mon.until(lambda: not app._pending and app._paint_timer is None)
        assert app.is_running and app._exception is None


async def test_a_replay_never_says_it_is_downloading_the_job(tmp_path):
    # A replay has no connection, so nothing is downloaded: the job listing's note said
    # "(downloading)" for the whole replay.
    path = tmp_path / "cell3.hsesrec"
    await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY", "JOB   WELD", "LINE  1 "))
        await r.until(lambda: r.shows("(no connection)"), "the listing's note is not shown")
        assert "downloading" not in r.text()


async def test_the_dashboards_keys_leave_a_watch_list_below_the_screen_alone(tmp_path):
    # At 80x24 the watch list was below the Dashboard's foot and cannot be scrolled to, but it had
    # the keyboard: d removed a watched value the operator could not see, e opened its editor.
    # Now the rows under the positions show one panel at a time (l): with the job listing there,
    # d shows the watch list and removes nothing (tests/tui/test_tui_watch_narrow.py).
    from hses_tui.tui.widgets.watch_list import WatchList

    async with monitor(tmp_path, size=(80, 24), watch=("D010", "B000")) as mon:
        watch = mon.app.panel("dashboard").query_one(WatchList)
        await mon.until(lambda: "Figure" in mon.text() and len(watch.items) == 2)
        await mon.press("l")
        await mon.until(lambda: "▸Job" in mon.text())
        await mon.press("d")
        await mon.until(lambda: any("watch list is shown now" in n for n in mon.notes()),
                        message="d did not say why nothing was removed")
        await mon.press("l")  # the job listing in its place again
        await mon.until(lambda: "▸Job" in mon.text())
        assert [str(i) for i in watch.items] == ["D010", "B000"]
        await mon.press("e")
        await mon.pilot.pause()
        assert mon.app.screen is mon.app.screen_stack[0]  # no editor for a value not on screen


async def test_where_the_watch_list_is_on_screen_d_removes_the_watched_value(tmp_path):
    from hses_tui.tui.widgets.watch_list import WatchList

    async with monitor(tmp_path, size=(120, 40), watch=("D010", "B000")) as mon:  # beside the axes
        watch = mon.app.panel("dashboard").query_one(WatchList)
        await mon.until(lambda: "Figure" in mon.text() and len(watch.items) == 2)
        await mon.press("d")
        await mon.until(lambda: [str(i) for i in watch.items] == ["B000"], message="d removed nothing")


async def test_enter_on_an_empty_watch_prompt_says_what_to_type(tmp_path):
    # The prompt's D010 is a placeholder: Enter on it said "'' is not a variable address".
    from hses_tui.tui.screens.dialogs import Prompt

    async with monitor(tmp_path) as mon:
        await mon.press("w")
        await mon.until(lambda: isinstance(mon.app.screen, Prompt))
        await mon.press("enter")
        await mon.until(lambda: "Type what to watch" in " ".join(mon.text().split()))
        assert "''" not in mon.text() and isinstance(mon.app.screen, Prompt)


async def test_active_alarms_never_read_are_not_said_to_be_none(tmp_path):
    # The controller answers the status but never the active alarms (from the first read on):
    # the Alarms screen said "no active alarm" (dimmed) under "NOT READ YET", which nothing read.
    import contextlib

    from reliability.freshness import drop_commands

    with contextlib.ExitStack() as stack:
        def prepare(sim):
            sim.state.raise_alarm(4107, "OUT OF RANGE")
            stack.enter_context(drop_commands(sim, {0x70, 0x30A}))

        async with monitor(tmp_path, prepare=prepare) as mon:
            await mon.show("alarms")
            await mon.until(lambda: "active alarms not read yet" in mon.text(), message=mon.text())
            assert "no active alarm" not in mon.text()
            stack.close()  # answered again: the alarm is shown
            await mon.until(lambda: "OUT OF RANGE" in mon.text(), message=mon.text())


async def test_a_log_entry_made_while_another_screen_is_shown_is_drawn_whole(tmp_path):
    # The Log opened once, then Files: Esc on a file list that gets no answer logs a line while
    # the Log is hidden (0 columns wide). Back on the Log it read " FILE" alone: no time, no text.
    import re

    async with monitor(tmp_path, prepare=lambda sim: setattr(sim.faults, "file_port_silent", True),
                       size=(120, 30)) as mon:
        await mon.show("log")
        await mon.until(lambda: "ONLINE: controller answers" in mon.text())
        await mon.show("files")
        await mon.until(lambda: "reading the list" in mon.text())
        await mon.press("escape")
        await mon.until(lambda: any(e.kind == "file" for e in mon.app.events))
        await mon.show("log")
        pattern = re.compile(r"\d\d:\d\d:\d\d FILE +file list \*\.JBI: cancelled by the operator")
        await mon.until(lambda: pattern.search(mon.text()), message=mon.text())


async def test_a_file_list_without_answer_says_what_to_check_at_80_columns(tmp_path):
    # The problem sat in the one-line bar beside the pattern: at 80 columns it read "file list
    # *.JBI: no answer from the" and what to check was cut off. It wraps under its own start.
    async with monitor(tmp_path, prepare=lambda sim: setattr(sim.faults, "file_port_silent", True),
                       size=(80, 24)) as mon:
        await mon.show("files")
        await mon.until(lambda: "no answer" in mon.text(), timeout=60)
        words = " ".join(mon.text().split())
        assert "no answer from the controller. Check the network, the address and that HSES is enabled." \
            in words, mon.text()
        mon.sim.faults.file_port_silent = False
        await mon.press("r")  # a list's count is one line again: the table right under it
        await mon.until(lambda: "10 file(s) matching" in mon.text())
        lines = mon.text().splitlines()
        at = next(n for n, line in enumerate(lines) if "10 file(s) matching" in line)
        assert lines[at + 1].strip() == "" and lines[at + 2].split()[0] == "Name", mon.text()


async def test_the_dashboard_does_not_say_no_alarm_before_the_status_was_read(tmp_path):
    # No status answer yet (an unknown host, a controller not answering from the start): the
    # Dashboard's first line said "No active alarm or error" under "Status ... NOT READ YET".
    from hses_tui.sim import SimConfig
    from hses_tui.tui.app import HsesApp
    from reliability.common import settings_for
    from reliability.freshness import drop_commands
    from sim_helpers import running_sim
    from tui_helpers import Monitor

    import contextlib

    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.raise_alarm(4107, "OUT OF RANGE")
        with contextlib.ExitStack() as silence:
            silence.enter_context(drop_commands(sim, {0x72, 0x70}))
            app = HsesApp(settings_for(sim, tmp_path))
            async with app.run_test(size=(100, 30)) as pilot:
                mon = Monitor(app, pilot, sim, [])
                banner = app.query_one("#alarm-banner")
                await mon.until(lambda: "Alarm state not read yet" in str(banner.render()), message=mon.text())
                assert "No active alarm" not in mon.text()
                silence.close()  # answered again: the alarm is shown
                await mon.until(lambda: "OUT OF RANGE" in str(banner.render()), message=mon.text())
