"""The app's small left-alone defects, each on the real app against the real simulator.

1. The status bar at 80 columns keeps the link state, the retry count, the data age and the badge
   while reads are retried; the address and the model give way first, one at a time.
4. A trend row taken away before its Mount is handled (the app closing right after it started,
   the trended keys changed in the same moment) is no traceback.
2a. Esc in the variable editor (before its confirmation) closes it and says "cancelled, nothing
   sent", as a cancelled confirmation does (9f1c413).
2b. The job select's list (a file list on the file port) is the operator's file work: the app's
   own name files give way to it, the Files screen names it, and Esc cancels it.
2c. Esc in the moment between a transfer's turn and its first request (the file port still held
   a moment) cancels it: nothing asked, nothing saved.
3. A control command cancelled is logged as CONTROL (a refused one too), a write as WRITE.
5. Another I/O area: the cursor starts on its first byte (the page shown is the area's first),
   not on the row number it had in the area left.
"""

from __future__ import annotations

import re

import pytest
from textual.app import App, ComposeResult
from textual.containers import Vertical
from textual.widgets import DataTable, Select
from test_tui_writes import open_editor, replace_text, writes_sent
from test_tui_files import select_file
from tui_helpers import monitor, screen_text

from hses_tui.sim import Faults
from hses_tui.tui.screens.choice import Choice
from hses_tui.tui.screens.dialogs import Confirm
from hses_tui.tui.screens.editor import VariableEditor
from hses_tui.tui.trend_series import Trends
from hses_tui.tui.widgets.trends import TrendPanel
from hses_tui.tui.widgets.watch_list import WatchList

RETRIES = re.compile(r"\d+ retr(y|ies)")


def top(mon) -> str:
    return mon.bar().splitlines()[0]


@pytest.mark.parametrize("columns", [80, 100])
async def test_the_bar_keeps_the_link_the_retries_and_the_age_while_reads_are_retried(tmp_path, columns):
    faults = Faults(seed=5)
    async with monitor(tmp_path, faults=faults, size=(columns, 24), interval=0.1, timeout=0.1) as mon:
        await mon.until(lambda: "ONLINE" in mon.bar())
        faults.loss = 0.3  # a lossy link: reads retried, the link TIMING OUT now and then
        # While it times out, the retry count is the telling part: it stays with the link state.
        await mon.until(lambda: "TIMING OUT" in top(mon) and RETRIES.search(top(mon)), 60.0,
                        message="TIMING OUT never shown with the retry count")
        line = top(mon)
        assert "data" in line and "READ-ONLY" in line, line
        faults.loss = 0.0
        # Steady again, the retries of the last minute still counted: what gave way is the address
        # ("127.0.0.1:port"), and at 80 columns the retries' long wording; the model stays.
        await mon.until(lambda: "ONLINE" in top(mon) and RETRIES.search(top(mon)), 30.0,
                        message="ONLINE never shown with the retry count")
        line = top(mon)
        assert "data" in line and "READ-ONLY" in line and "cell-test" in line, line
        assert "YRC1000" in line, line  # the model stays while it fits
        assert "127.0.0.1" not in line, line
        wording = r"retr(y|ies) in the last minute" if columns == 100 else r"retr(y|ies)/min"
        assert re.search(wording, line), line


class TrendsApp(App):
    def compose(self) -> ComposeResult:
        yield TrendPanel()


@pytest.mark.parametrize("then", ["other keys", "close"])
async def test_a_trend_row_gone_before_it_is_mounted_is_no_traceback(then):
    trends = Trends()
    for key, value in (("speed", 100.0), ("torque S", -4.0)):
        trends.add(key, 1.0, value, "%")
    app = TrendsApp()
    async with app.run_test(size=(80, 6)) as pilot:
        panel = app.query_one(TrendPanel)
        panel.show(trends, ["speed"])
        if then == "other keys":  # in the same moment: the speed row is removed before its Mount
            panel.show(trends, ["torque S"])
            await pilot.pause()
            assert "torque S" in screen_text(app) and "-4 %" in screen_text(app), screen_text(app)
        else:
            app.exit()
    # run_test re-raises what the app raised: before, NoMatches from TrendRow.on_mount.
    assert app.return_code in (0, None)


class WatchApp(App):
    def compose(self) -> ComposeResult:
        yield Vertical(id="box")


@pytest.mark.parametrize("then", ["removed", "close"])
async def test_a_watch_list_gone_before_it_is_mounted_is_no_traceback(then):
    app = WatchApp()
    async with app.run_test(size=(80, 6)):
        watch = WatchList()
        app.query_one("#box").mount(watch)
        if then == "removed":
            watch.remove()
        else:
            app.exit()
    assert app.return_code in (0, None)  # before: NoMatches '.watch-head' from WatchList.on_mount


async def test_another_io_area_puts_the_cursor_on_its_first_byte(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("io")
        panel = mon.app.panel("io")
        table = panel.query_one("#io-table", DataTable)
        await mon.until(lambda: table.row_count == panel.page)
        table.focus()
        await mon.press("down", "down", "down", "right", "right", "right", "right")  # bit 1 of row 3
        await mon.until(lambda: panel.byte_under_cursor() == panel.start + 3)
        other = panel.areas[1]
        panel.query_one("#area", Select).value = other.name  # the operator's choice in the list
        await mon.until(lambda: panel.area is other and not panel._kept_rows
                        and f"b{other.first}" in table.rows, message=f"the {other.name} area never came")
        # Where the area's first page starts; the column (the bit looked at) stays.
        assert panel.byte_under_cursor() == other.first, (panel.byte_under_cursor(), other.first)
        assert table.cursor_column == 4
        assert f"#{other.first * 10 + 1:05d}" in mon.text(), mon.text()  # the line under the table


def cancels(mon) -> list[tuple[str, str]]:
    return [(e.kind, e.text) for e in mon.app.session.events if "cancelled" in e.text or "not sent" in e.text]


async def test_esc_in_the_variable_editor_says_cancelled_nothing_sent(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await open_editor(mon, "B005")
        await replace_text(mon, "#value", "7")
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, VariableEditor), message="Esc left the editor open")
        await mon.until(lambda: "Edit B005: cancelled, nothing sent" in mon.notes(),
                        message=f"the cancel was not said: {mon.notes()}")
        assert cancels(mon) == [("write", "Edit B005: cancelled, nothing sent")]
        assert writes_sent(mon) == []
        # Its slot is given back: the editor opens again.
        await open_editor(mon, "B005")


async def test_a_control_command_cancelled_is_logged_as_control(tmp_path):
    async with monitor(tmp_path, allow_control=True) as mon:  # TEACH: servo power would be refused
        await mon.press("o")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.press("enter")  # on Cancel
        await mon.until(lambda: cancels(mon), message="the cancel was not logged")
        assert [kind for kind, _ in cancels(mon)] == ["control"], cancels(mon)
        await mon.show("log")
        await mon.until(lambda: any("CONTROL" in line and "servo power: not sent" in line
                                    for line in mon.text().splitlines()), message="not CONTROL on the Log")
        assert mon.sim.counters.controls == []


async def test_the_job_select_list_is_operator_file_work_and_esc_cancels_it(tmp_path):
    faults = Faults()
    async with monitor(tmp_path, faults=faults, allow_control=True) as mon:
        context = mon.app.context
        await mon.until(lambda: context.report is not None and not context._busy(), message="names never in")
        faults.file_port_silent = True  # the list's answer does not come: it stays on the port
        await mon.press("j")
        await mon.until(lambda: context.operator_work == "job list *.JBI" and mon.app.client.transferring,
                        message="the job list is not the operator's file work")
        await mon.press("escape")
        await mon.until(lambda: any(n.startswith("the job list") for n in mon.notes()) and not context.operator_work)
        said = [n for n in mon.notes() if n.startswith("the job list")]
        assert said == ["the job list: cancelled, nothing sent"], said
        assert not isinstance(mon.app.screen, Choice)
        # The list's transfer is over; one on the port now is the app's own (the running job or
        # a name file read once the port is free: seen in a fresh clone's run), never the list.
        assert not mon.app.client.transferring or context._in_transfer, "the job list is still on the port"
        faults.file_port_silent = False
        await mon.press("j")  # the control slot was given back: the list is read again
        await mon.until(lambda: isinstance(mon.app.screen, Choice), message="the job list never opened")


async def test_esc_before_a_downloads_first_request_cancels_it(tmp_path):
    async with monitor(tmp_path) as mon:
        name, client, context = "TEST.JBI", mon.app.client, mon.app.context
        await select_file(mon, name)
        await mon.until(lambda: not context._busy())  # its preview read (a save of TEST.JBI) done

        def saves() -> int:
            return len([f for f in mon.sim.counters.files if f == ("save", name)])

        before = saves()
        # The file port held a moment longer, as by the app's own name file giving way: the
        # download's turn comes (it is the operator's work on the port) before its first request.
        await client._file_lock.acquire()
        try:
            await mon.press("d")
            await mon.until(lambda: context.operator_work == f"download {name}")
            assert not client.transferring
            await mon.press("escape")
        finally:
            client._file_lock.release()
        panel = mon.app.panel("files")
        await mon.until(lambda: not context.operator_work and not client.transferring
                        and (f"download {name}: cancelled" in mon.text() or f"downloaded {name}" in mon.text()))
        assert f"download {name}: cancelled; nothing was saved" in mon.text(), mon.text()
        assert not (tmp_path / "downloads" / name).exists()
        assert saves() == before  # not asked for
        await mon.until(lambda: any(e.text == f"download {name}: cancelled by the operator before it started"
                                    for e in mon.app.session.events))
        assert panel.selected() == name


async def test_the_job_select_list_cancelled_says_so_as_control(tmp_path):
    async with monitor(tmp_path, allow_control=True) as mon:
        await mon.press("j")
        choice = await mon.until(lambda: isinstance(mon.app.screen, Choice) and mon.app.screen)
        await mon.until(lambda: choice.query_one("#choices").option_count == len(choice.choices))
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, Choice))
        await mon.until(lambda: "job select: cancelled, nothing sent" in mon.notes(),
                        message=f"the cancel was not said: {mon.notes()}")
        assert cancels(mon) == [("control", "job select: cancelled, nothing sent")]
        assert mon.sim.counters.controls == []


async def test_the_help_says_what_esc_does(tmp_path):
    # Esc cancels the operator's file work on every screen (app binding): the help did not say so.
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.press("question_mark")
        await mon.until(lambda: "this help" in mon.text())
        assert "Esc" in mon.text() and "cancel your file list or transfer" in mon.text(), mon.text()


async def test_a_download_into_a_folder_that_does_not_exist_says_so_and_writes_nothing(tmp_path):
    # Seen in the 80x24 tryout: --download-dir naming no folder saved TEST.JBI as a file of the
    # folder's name (the client takes a path that is no folder as the file to write).
    missing = tmp_path / "no-such-folder"
    async with monitor(tmp_path, download_dir=missing) as mon:
        await select_file(mon, "TEST.JBI")
        await mon.press("d")
        await mon.until(lambda: any("does not exist" in n for n in mon.notes()),
                        message=f"not said: {mon.notes()}")
        assert not missing.exists()  # no file of the folder's name either
        assert not any("transfer failed" in n for n in mon.notes()), mon.notes()  # none was made
        assert "no-such-folder" in next(n for n in mon.notes() if "does not exist" in n)


async def test_a_file_list_ended_by_esc_says_cancelled_in_the_operators_words(tmp_path):
    faults = Faults()
    async with monitor(tmp_path, faults=faults) as mon:
        await mon.show("files")
        panel, context = mon.app.panel("files"), mon.app.context
        await mon.until(lambda: "TEST.JBI" in panel.names and not context._busy())
        faults.file_port_silent = True  # the list's answer does not come: it stays on the port
        await mon.press("r")
        await mon.until(lambda: context.operator_work == "file list *.JBI" and mon.app.client.transferring)
        await mon.press("escape")
        await mon.until(lambda: "file list *.JBI: cancelled; r lists again" in mon.text(), message="not said")
        assert "transfer failed" not in mon.text()
