"""The watch list below 118 columns (issue 11 §3, §6): at 80x24 and 100x32 the rows under the
positions hold one of trends, watch list and job listing, ``l`` shows the next; the watch list is
read, edited, reordered and removed there while the status bar, the active alarm, the job line
and the positions stay on screen. And one toast per change of the list (a tryout finding)."""

from __future__ import annotations

from textual.widgets import DataTable, Input

from hses_tui.tui.screens.dialogs import Confirm
from hses_tui.tui.screens.editor import VariableEditor
from hses_tui.tui.widgets.watch_list import WatchList
from test_tui_overview import CONFIG, config_file, pin, watch_rows
from tui_helpers import Monitor, monitor


def shown_rows(mon: Monitor) -> list[list[str]]:
    """The watch list's rows as the terminal shows them (item, name, value, age), in order."""
    table = mon.app.panel("dashboard").query_one("#watch-table", DataTable)
    items = [str(i) for i in mon.app.panel("dashboard").query_one(WatchList).items]
    rows = []
    for line in mon.text().splitlines():
        words = line.split()
        if words and words[0] in items and table.region.height:
            rows.append(words)
    return rows


def missing(mon: Monitor) -> list[str]:
    """What 80x24 must always show (issue 11 §6) and does not: the status bar, the alarms' line,
    the job (its line in the status bar, the #job box) and the positions."""
    text = mon.text()
    lines = text.splitlines()
    wanted = {"status bar": "ONLINE" in lines[0] and "SERVO" in lines[1],
              "job line": " L" in lines[1].split("SERVO")[-1],
              "alarms": "No active alarm" in text or "ALARM  " in text, "job": "JOB   " in text,
              "positions": all(f"  {axis} " in text for axis in "SLURBT") and "Figure" in text}
    return [what for what, seen in wanted.items() if not seen]


async def test_at_80x24_the_watch_list_shows_what_the_controller_holds_beside_what_must_stay(tmp_path):
    async with monitor(tmp_path, size=(80, 24), watch=("D010", "B000")) as mon:
        mon.sim.state.d[10], mon.sim.state.b[0] = -123456, 17
        await mon.until(lambda: [r[:1] + r[-3:] for r in shown_rows(mon)]
                        == [["D010", "-123456", "<1", "s"], ["B000", "17", "<1", "s"]],
                        message="the watch list is not on screen with the simulator's values")
        # The job line comes with the job's listing, over the file port after the first status.
        await mon.until(lambda: not missing(mon), message=f"not shown: {missing(mon)}")
        assert "▸Watch list (2)" in mon.text()
        # An alarm's banner takes its rows from the panel, never from the positions.
        mon.sim.state.raise_alarm(1377, "ENCODER DISCONNECTION", data=3)
        await mon.until(lambda: "1377" in mon.text() and not missing(mon) and shown_rows(mon),
                        message="an alarm pushed out what must stay, or all of the watch list")
        # l: the job listing, then the trends, then the watch list again; what must stay stays.
        await mon.press("l")
        await mon.until(lambda: "▸Job" in mon.text() and not shown_rows(mon))
        await mon.press("l")
        await mon.until(lambda: "▸Trends" in mon.text() and "speed " in mon.text())
        assert not missing(mon), mon.text()
        await mon.press("l")
        await mon.until(lambda: len(shown_rows(mon)) == 2 and not missing(mon))


async def test_at_80x24_reorder_and_remove_in_the_panel_change_the_saved_profile(tmp_path):
    path = config_file(tmp_path)
    async with monitor(tmp_path, size=(80, 24), profile="cell-test", config_file=path, watch=("B000",)) as mon:
        await pin(mon, "D010")
        await pin(mon, "I003")
        await mon.until(lambda: [r[0] for r in shown_rows(mon)] == ["B000", "D010", "I003"])
        # The keyboard is on the watch list where it is shown: down, then move it up.
        mon.app.panel("dashboard").focus_main()
        await mon.press("down", "shift+up")
        await mon.until(lambda: [r[0] for r in shown_rows(mon)] == ["D010", "B000", "I003"])
        assert 'watch = ["D010", "B000", "I003"]' in path.read_text(encoding="utf-8")
        await mon.press("down", "d")
        await mon.until(lambda: [r[0] for r in shown_rows(mon)] == ["D010", "I003"])
    assert path.read_text(encoding="utf-8") == CONFIG.replace('watch = ["B000"]', 'watch = ["D010", "I003"]')


async def test_at_80x24_a_watched_value_is_edited_in_the_panel_after_the_confirmation(tmp_path):
    async with monitor(tmp_path, size=(80, 24), allow_writes=True, watch=("D010",)) as mon:
        mon.sim.state.d[10] = 5
        await mon.until(lambda: [r[:2] for r in shown_rows(mon)] == [["D010", "5"]])
        mon.app.panel("dashboard").focus_main()
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor), message=str(mon.notes()))
        field = mon.app.screen.query_one("#value", Input)
        field.focus()
        await mon.press("home", "ctrl+k")
        await mon.type("4242")
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert mon.sim.counters.writes == []
        await mon.click("#ok")
        await mon.until(lambda: [r[:2] for r in shown_rows(mon)] == [["D010", "4242"]])
        assert mon.sim.counters.writes == [("D010", 4242)]


async def test_at_100x32_a_key_for_a_hidden_watch_list_shows_it_and_changes_nothing(tmp_path):
    async with monitor(tmp_path, size=(100, 32), watch=("D010", "B000")) as mon:
        watch = mon.app.panel("dashboard").query_one(WatchList)
        mon.sim.state.d[10], mon.sim.state.b[0] = 77, 42
        await mon.until(lambda: [[r[0], r[-3]] for r in shown_rows(mon)] == [["D010", "77"], ["B000", "42"]])
        await mon.press("l")  # the job listing in its place
        await mon.until(lambda: "▸Job" in mon.text() and not shown_rows(mon))
        await mon.press("d")
        await mon.until(lambda: any("watch list is shown now" in n for n in mon.notes()),
                        message="d did not say why nothing was removed")
        assert [str(i) for i in watch.items] == ["D010", "B000"]
        await mon.until(lambda: len(shown_rows(mon)) == 2 and "▸Watch list (2)" in mon.text())
        await mon.press("d")  # now on screen: the row under the cursor goes
        await mon.until(lambda: [r[0] for r in shown_rows(mon)] == ["B000"], message="d removed nothing")
        assert [str(i) for i in watch.items] == ["B000"]


async def test_where_even_the_panel_does_not_fit_the_keys_change_nothing(tmp_path):
    async with monitor(tmp_path, size=(80, 19), watch=("D010", "B000")) as mon:
        watch = mon.app.panel("dashboard").query_one(WatchList)
        await mon.until(lambda: "Figure" in mon.text() and len(watch.items) == 2)
        await mon.press("d")
        await mon.until(lambda: any("does not fit at 80x19" in n for n in mon.notes()), message=str(mon.notes()))
        assert [str(i) for i in watch.items] == ["D010", "B000"]


async def test_each_change_of_the_watch_list_says_so_once(tmp_path):
    # Tryout: each add, move and removal also showed "The watch list is kept for this session
    # only ..." (the same toast again and again, two toasts saying "watch list" for one add).
    async with monitor(tmp_path, size=(120, 40), watch=("B000",)) as mon:
        await pin(mon, "D010")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["B000", "D010"])
        mon.app.panel("dashboard").query_one("#watch-table").focus()
        await mon.press("down", "shift+up")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["D010", "B000"])
        await mon.press("d")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["B000"])
        await pin(mon, "I003")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["B000", "I003"])
        notes = [n for n in mon.notes() if "watch list" in n]
        assert notes == [
            "D010 added to the watch list (kept for this session only: start with --profile NAME to save it "
            "in the config file)",
            "D010 removed from the watch list",
            "I003 added to the watch list",
        ], notes


async def test_narrowed_with_the_keyboard_on_a_watch_list_that_goes_the_dashboards_keys_still_work(tmp_path):
    async with monitor(tmp_path, size=(120, 40)) as mon:  # an empty watch list: trends first below 118
        dashboard = mon.app.panel("dashboard")
        dashboard.focus_main()
        await mon.until(lambda: mon.app.focused is dashboard.query_one("#watch-table"))
        await mon.pilot.resize_terminal(80, 24)
        await mon.until(lambda: "▸Trends" in mon.text())
        await mon.press("g")  # a Dashboard key: it reaches the Dashboard, not a hidden table
        await mon.until(lambda: any("Dashboard shows R1" in n for n in mon.notes()), message=str(mon.notes()))


async def test_at_80x24_four_active_alarms_leave_the_positions_on_screen(tmp_path):
    # Each alarm with what to check took two or three rows: four pushed the axes off the screen.
    async with monitor(tmp_path, size=(80, 24), watch=("D010",)) as mon:
        for code, name in ((1377, "ENCODER DISCONNECTION"), (4107, "OUT OF RANGE (ABSO DATA)"),
                           (1220, "LAN PARAMETER ERROR"), (4460, "DIVIDE BY ZERO")):
            mon.sim.state.raise_alarm(code, name, data=1)
        await mon.until(lambda: all(f"ALARM  {c}" in mon.text() for c in (1377, 4107, 1220, 4460))
                        and not missing(mon), message=f"not shown: {missing(mon)}")
        assert "check 4460: " in mon.text()  # what to check, for the newest, on one line
        await mon.pilot.resize_terminal(120, 40)  # room: what to check for each, in full
        await mon.until(lambda: "check: Check the encoder cable" in mon.text())
