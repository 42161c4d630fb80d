"""The Dashboard's alarms first, watch list and trends; the Alarms screen's merged history and CSV
(issue 11 items 1, 3, 5), against the simulator over loopback."""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

from textual.widgets import DataTable, Input

from hses_tui.context import Signal
from hses_tui.protocol import Address, VarType
from hses_tui.tui.screens.dialogs import Confirm, Prompt
from hses_tui.tui.screens.editor import VariableEditor
from hses_tui.tui.screens.trends import TrendView
from tui_helpers import Monitor, monitor

CONFIG = """# the operator's own file: comments and other settings stay
interval = 0.5

[controllers.cell-test]
host = "127.0.0.1"   # the cell's controller
watch = ["B000"]

[controllers.other]
host = "10.0.0.9"
watch = ["D001"]
"""


def config_file(tmp_path: Path) -> Path:
    path = tmp_path / "config.toml"
    path.write_text(CONFIG, encoding="utf-8")
    return path


def watch_rows(mon: Monitor) -> list[tuple[str, ...]]:
    table = mon.app.panel("dashboard").query_one("#watch-table", DataTable)
    return [tuple(str(c) for c in table.get_row_at(r)) for r in range(table.row_count)]


async def pin(mon: Monitor, text: str) -> None:
    """w on the Dashboard (nothing under a cursor): the prompt asks which value."""
    await mon.show("dashboard")
    await mon.press("w")
    await mon.until(lambda: isinstance(mon.app.screen, Prompt))
    await mon.type(text)
    await mon.press("enter")
    await mon.until(lambda: not isinstance(mon.app.screen, Prompt))


async def test_an_alarm_raised_in_the_simulator_shows_first_with_what_to_check(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        assert "No active alarm or error" in mon.text()
        mon.sim.state.raise_alarm(1377, "ENCODER DISCONNECTION", data=3)
        await mon.until(lambda: "1377" in mon.text() and "check: Check the encoder cable" in mon.text())
        lines = mon.text().splitlines()
        tabs = next(i for i, line in enumerate(lines) if "1 Dashboard" in line)
        banner = next(i for i, line in enumerate(lines) if "ALARM  1377" in line and i > tabs)
        bits = next(i for i, line in enumerate(lines) if "STEP" in line)
        assert tabs < banner < bits  # above everything but the status bar (and the tabs)
        assert "ENCODER DISCONNECTION" in lines[banner] and "sub 3" in lines[banner]
        assert "1377 ENCODER DISCONNECTION" in mon.bar()  # the newest one's code and name
        mon.sim.state.clear_alarms()
        await mon.until(lambda: "No active alarm or error" in mon.text())
        assert "1377" not in mon.bar()


async def test_merged_history_newest_first_filtered_and_exported_as_csv(tmp_path):
    def history(sim) -> None:
        st = sim.state
        st.history = {k: [] for k in st.history}
        st.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=8, time="2026/01/02 10:00", category=1000,
                       history=True)
        st.raise_alarm(20, "CPU COMMUNICATION ERROR", time="2026/01/03 09:00", category=0)
        st.raise_alarm(8001, "=WIRE STICK", time="2026/01/01 08:00", category=2000)
        st.clear_alarms()

    downloads = tmp_path / "downloads"
    async with monitor(tmp_path, prepare=history, download_dir=downloads) as mon:
        await mon.show("alarms")
        table = mon.app.panel("alarms").query_one("#history", DataTable)
        await mon.until(lambda: table.row_count == 3)
        rows = [[str(c) for c in table.get_row_at(r)] for r in range(3)]
        assert [(r[0], r[1]) for r in rows] == [("major", "20"), ("minor", "4107"), ("user (system)", "8001")]
        await mon.press("slash")
        await mon.type("abso")
        await mon.until(lambda: table.row_count == 1 and str(table.get_row_at(0)[1]) == "4107")
        await mon.press("enter", "x")
        await mon.until(lambda: list(downloads.glob("alarm-history-*.csv")))
        only = mon.app.panel("alarms").shown_entries()
        assert len(only) == 1
        # Clear the filter: all three, as the CLI writes them (a formula-like name made harmless).
        mon.app.panel("alarms").query_one("#history-filter", Input).value = ""
        await mon.until(lambda: table.row_count == 3)
        for old in downloads.glob("*.csv"):
            filtered = old.read_bytes()
            old.unlink()
        mon.app.panel("alarms").action_export()
        await mon.until(lambda: list(downloads.glob("alarm-history-*.csv")))
        (path,) = downloads.glob("*.csv")
        assert not list(downloads.glob(".*"))  # no temporary file left behind
    got = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    assert got == [["time", "code", "sub_code", "name", "category"],
                   ["2026/01/03 09:00", "20", "0", "CPU COMMUNICATION ERROR", "major"],
                   ["2026/01/02 10:00", "4107", "8", "OUT OF RANGE (ABSO DATA)", "minor"],
                   ["2026/01/01 08:00", "8001", "0", "'=WIRE STICK", "user (system)"]]
    assert filtered.decode().splitlines()[1:] == ["2026/01/02 10:00,4107,8,OUT OF RANGE (ABSO DATA),minor"]


async def test_a_pinned_value_shows_what_the_controller_holds_and_is_saved_in_the_profile(tmp_path):
    path = config_file(tmp_path)
    # 120x40: the watch list beside the axes, on screen (d, e and shift+arrows act only there)
    async with monitor(tmp_path, size=(120, 40), profile="cell-test", config_file=path, watch=("B000",)) as mon:
        mon.sim.state.b[0] = 17
        await mon.until(lambda: watch_rows(mon) and watch_rows(mon)[0][2] == "17")
        await pin(mon, "D010")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["B000", "D010"])
        mon.sim.state.d[10] = -123456
        await mon.until(lambda: watch_rows(mon)[1][2] == "-123456", message="the written value never showed")
        # From the Variables screen: w pins the variable under the cursor.
        await mon.jump("variables", "I003")
        table = mon.app.panel("variables").query_one("#var-table", DataTable)
        await mon.until(lambda: table.row_count and str(table.get_row_at(table.cursor_row)[0]) == "I003")
        await mon.press("w")
        await mon.show("dashboard")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["B000", "D010", "I003"])
        # Reorder and remove in the panel.
        mon.app.panel("dashboard").query_one("#watch-table").focus()
        await mon.press("down", "shift+up")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["D010", "B000", "I003"])
        await mon.press("down", "d")
        await mon.until(lambda: [r[0] for r in watch_rows(mon)] == ["D010", "I003"])
    expected = CONFIG.replace('watch = ["B000"]', 'watch = ["D010", "I003"]')
    assert path.read_text(encoding="utf-8") == expected  # only that line changed


async def test_a_watched_value_edited_in_the_panel_is_written_once_after_the_confirmation(tmp_path):
    async with monitor(tmp_path, size=(120, 40), allow_writes=True, watch=("D010",)) as mon:  # on screen
        mon.sim.state.d[10] = 5
        await mon.until(lambda: watch_rows(mon) and watch_rows(mon)[0][2] == "5")
        mon.app.panel("dashboard").query_one("#watch-table").focus()
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor), message=str(mon.notes()))
        field = mon.app.screen.query_one("#value", Input)
        field.focus()
        await mon.press("home", "ctrl+k")
        await mon.type("4242")
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert mon.sim.counters.writes == []  # nothing before the confirmation
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.d[10] == 4242)
        await mon.until(lambda: watch_rows(mon)[0][2] == "4242")
        assert mon.sim.counters.writes == [("D010", 4242)]


async def test_the_trends_grow_with_each_read_and_the_view_has_a_time_axis(tmp_path):
    async with monitor(tmp_path, size=(120, 40), watch=("D010",)) as mon:
        dashboard = mon.app.panel("dashboard")
        counts = []
        for value in (10, 20, 30):
            mon.sim.state.d[10] = value
            await mon.until(lambda: dashboard.trends.get("watch D010") is not None and
                            dashboard.trends.get("watch D010").latest == value, timeout=20)
            counts.append(len(dashboard.trends.get("watch D010").samples))
        assert counts[0] < counts[1] < counts[2]  # it grows with the reads
        series = dashboard.trends.get("watch D010")
        assert series.values()[-1] == 30.0 and 20.0 in series.values() and 10.0 in series.values()
        row = next(r for r in dashboard.query("TrendRow") if r.key == "watch D010")
        await mon.until(lambda: len(row._data) >= 3 and row._data[-1] == 30.0)  # the sparkline's own data
        await mon.until(lambda: dashboard.trends.get("speed") is not None
                        and dashboard.trends.get("torque 0") is not None)
        await mon.until(lambda: "Trends  newest right" in mon.text())
        await mon.press("v")
        await mon.until(lambda: isinstance(mon.app.screen, TrendView))
        # The axis: the oldest sample's age, the middle's, the newest's. The newest is "now" only
        # while under 1 s old: a sample every 2 s, drawn once a second (a slow machine: "-0:01").
        axis = re.compile(r"-\d+:\d\d +-\d+:\d\d +(now|-\d+:\d\d)$", re.M)
        await mon.until(lambda: "samples" in mon.text() and axis.search(mon.text()))
        assert mon.app.screen.key == "speed"


async def test_a_watch_list_whose_read_fails_is_dimmed_and_says_why(tmp_path):
    from reliability.freshness import drop_commands, header

    async with monitor(tmp_path, watch=("D010",)) as mon:
        mon.sim.state.d[10] = 77
        watch = mon.app.panel("dashboard").query_one("#watch-list")
        await mon.until(lambda: watch_rows(mon) and watch_rows(mon)[0][2] == "77")
        await mon.until(lambda: header(mon, "dashboard") == "" and not watch.has_class("-stale-part"))
        with drop_commands(mon.sim, {VarType.D.value.single}):  # the D read, nothing else
            await mon.until(lambda: "Watch list" in header(mon, "dashboard"))
            words = header(mon, "dashboard")
            assert "STALE" in words and "D010" in words, words
            assert watch.has_class("-stale-part")
            assert watch_rows(mon)[0][2] == "77"  # the old value stays, dimmed and marked
            await mon.until(lambda: watch_rows(mon)[0][3] not in ("<1 s", "-"))  # and its age grows
        await mon.until(lambda: header(mon, "dashboard") == "" and not watch.has_class("-stale-part"))


async def test_watched_values_carry_the_controllers_own_names(tmp_path):
    async with monitor(tmp_path, watch=("I000", "#00010", "D099")) as mon:
        names = await mon.until(lambda: mon.app.context.names, timeout=20, message="no names read")
        variable, signal = names.name_of(Address(VarType.I, 0)), names.name_of(Signal(10))
        assert variable and signal  # what the simulator's VARNAME.DAT / IONAME.DAT name
        await mon.until(lambda: [r[1] for r in watch_rows(mon)[:2]] == [variable, signal])
        assert watch_rows(mon)[2][1] == ""  # no name: the bare address, nothing made up


async def test_a_trend_whose_read_fails_stops_growing_and_dims(tmp_path):
    from reliability.freshness import drop_commands

    async with monitor(tmp_path, size=(120, 40)) as mon:
        dashboard = mon.app.panel("dashboard")
        rows = lambda: {r.key: r for r in dashboard.query("TrendRow")}  # noqa: E731
        await mon.until(lambda: "torque 0" in rows() and "speed" in rows())
        with drop_commands(mon.sim, {0x77}):  # torque only
            torque = rows()["torque 0"]
            await mon.until(lambda: torque.has_class("-stale-part"))
            before = len(dashboard.trends.get("torque 0").samples)
            speed = len(dashboard.trends.get("speed").samples)
            await mon.until(lambda: len(dashboard.trends.get("speed").samples) > speed, timeout=20)
            assert len(dashboard.trends.get("torque 0").samples) == before  # nothing carried over the gap
            assert not rows()["speed"].has_class("-stale-part")
        await mon.until(lambda: not torque.has_class("-stale-part"))


async def test_another_session_shown_leaves_nothing_of_the_previous_one(tmp_path):
    """A fleet shows another member's session in the same screens (tui/fleet.py): the trends and
    watched values of the previous one must not stay on screen as if they were the new one's."""
    from hses_tui.session import ControllerSession

    async with monitor(tmp_path, watch=("D010",)) as mon:
        mon.sim.state.d[10] = 4711
        dashboard = mon.app.panel("dashboard")
        await mon.until(lambda: watch_rows(mon) and watch_rows(mon)[0][2] == "4711")
        await mon.until(lambda: dashboard.trends.get("watch D010") is not None)
        mon.app.workers.cancel_group(mon.app, "poller")  # the first session stops being read
        mon.app.session = ControllerSession("other", clock=mon.app.clock)
        dashboard.show_freshness({})
        await mon.until(lambda: watch_rows(mon)[0][2] == "not read yet")
        assert dashboard.trends.series == {}
        await mon.until(lambda: not dashboard.query("TrendRow"))


async def test_pinning_what_the_exporter_cannot_export_says_so_when_saved(tmp_path):
    path = config_file(tmp_path)
    async with monitor(tmp_path, profile="cell-test", config_file=path, watch=("B000",)) as mon:
        await pin(mon, "#20010")
        await mon.until(lambda: any("will refuse #20010" in n for n in mon.notes()), message=str(mon.notes()))
        assert 'watch = ["B000", "#20010"]' in path.read_text(encoding="utf-8")
        assert not any("will refuse B000" in n for n in mon.notes())


async def test_the_trends_view_keeps_the_status_bar_on_screen_and_live(tmp_path):
    async with monitor(tmp_path, size=(100, 30)) as mon:
        await mon.until(lambda: "ONLINE" in mon.text().splitlines()[0])
        await mon.press("v")
        await mon.until(lambda: isinstance(mon.app.screen, TrendView))
        top = lambda: mon.text().splitlines()[0]  # noqa: E731
        await mon.until(lambda: "ONLINE" in top() and "cell-test" in top(), message="no status bar")
        mon.sim.silent = True  # the link goes while the view is open: the bar says so there
        await mon.until(lambda: "TIMING OUT" in top() or "OFFLINE" in top(), timeout=20)
        mon.sim.silent = False
        await mon.until(lambda: "ONLINE" in top() or "TIMING OUT" in top(), timeout=20)
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, TrendView))
        assert mon.app.bar.state.link != "" and "cell-test" in mon.text().splitlines()[0]
