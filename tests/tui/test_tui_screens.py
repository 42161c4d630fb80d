"""Every screen shows what the simulator holds (real UDP on loopback, the real app under pilot)."""

from __future__ import annotations

from textual.widgets import DataTable, TabbedContent

from hses_tui.sim import SimConfig
from hses_tui.tui.screens.help import Help
from hses_tui.tui.widgets.lines import LineTable
from tui_helpers import monitor


async def test_status_bar_and_dashboard_show_the_cell(tmp_path):
    def prepare(sim):
        st = sim.state
        st.set_mode("PLAY", remote=True)
        st.servo = True
        st.hold_pendant = True
        st.job.job = b"WELD-A07"
        st.job.line = 12
        st.job.step = 7
        st.group("R1").set_pulse([1111, -2222, 3333, 4444, 5555, 6666])

    async with monitor(tmp_path, prepare=prepare) as mon:
        # The job and the positions are read (and aged) apart: wait for both.
        await mon.until(lambda: "WELD-A07" in mon.text() and "-2222" in mon.text())
        text = mon.text()
        bar = text.splitlines()[:2]
        assert "cell-test" in bar[0] and "ONLINE" in bar[0] and "READ-ONLY" in bar[0]
        assert "YRC1000" in bar[0]
        assert "PLAY REMOTE" in bar[1] and "AUTO" in bar[1] and "SERVO ON" in bar[1]
        assert "HOLD (pendant)" in bar[1]
        assert "LINE  12   STEP 7" in text
        # Status bits by name, on/off shown by symbol, not only colour.
        assert "■ PLAY" in text and "□ TEACH" in text and "■ HOLD PENDANT" in text
        axes = mon.app.panel("dashboard").query_one("#axes", LineTable)
        assert [axes.row(i)[1] for i in range(6)] == ["1111", "-2222", "3333", "4444", "5555", "6666"]
        assert [axes.row(i)[0] for i in range(6)] == ["S", "L", "U", "R", "B", "T"]
        # On screen: the header, then one line per axis, numbers right-aligned in their columns.
        lines = text.splitlines()
        head = next(i for i, l in enumerate(lines) if "Axis" in l and "Pulse" in l and "Torque %" in l)
        assert lines[head + 1].split()[:2] == ["S", "1111"] and lines[head + 2].split()[:2] == ["L", "-2222"]
        assert lines[head + 1].index("1111") + 4 == lines[head + 2].index("-2222") + 5


async def test_dashboard_steps_through_the_control_groups(tmp_path):
    def prepare(sim):
        sim.state.group("B1").set_pulse([150000])
        sim.state.group("S1").set_pulse([90000, -45000])

    config = SimConfig(motion=False, base_axes=1, station_axes=2)
    async with monitor(tmp_path, config=config, prepare=prepare) as mon:
        axes = mon.app.panel("dashboard").query_one("#axes", LineTable)
        await mon.until(lambda: axes.row_count >= 6 and "R1" in mon.text())
        assert mon.app.info.groups == ("R1", "B1", "S1")
        await mon.pilot.press("g")
        await mon.until(lambda: axes.row_count == 1 and axes.row(0)[1] == "150000", message="B1 never shown")
        assert axes.row(0)[3] == "-"  # a base has no cartesian current position over HSES
        assert "B1" in mon.text()
        await mon.pilot.press("g")
        await mon.until(lambda: axes.row_count == 2 and [axes.row(i)[1] for i in range(2)] == ["90000", "-45000"],
                        message="S1 never shown")
        await mon.pilot.press("g")
        await mon.until(lambda: axes.row_count >= 6 and "R1" in mon.text(), message="back to R1 never shown")


async def test_alarms_screen_active_and_history_and_log(tmp_path):
    def prepare(sim):
        sim.state.add_history(sim.state.raise_alarm(1377, "ENCODER DISCONNECTED", data=2, sub_info="[PG#3]",
                                                    history=False), 0)
        sim.state.clear_alarms()

    async with monitor(tmp_path, prepare=prepare) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "ENCODER DISCONNECTED" in mon.text(), message="history not shown")
        line = next(l for l in mon.text().splitlines() if "ENCODER DISCONNECTED" in l)
        assert "1377" in line and "[PG#3]" in line  # the history's sub-code string (0x30B)
        mon.sim.state.raise_alarm(4460, "DIVIDE BY ZERO", data=3, history=False, sub_info="[SV#1]")
        await mon.until(lambda: "DIVIDE BY ZERO" in mon.text())
        # Below the status bar (which names the newest alarm too): the Alarms screen's own row.
        line = next(l for l in mon.text().splitlines()[2:] if "DIVIDE BY ZERO" in l)
        assert "4460" in line and "[SV#1]" in line  # the sub-code string of 0x30A
        assert "ALARM" in mon.text().splitlines()[1]
        assert any("raised 4460 DIVIDE BY ZERO" in e.text for e in mon.app.events)
        mon.sim.state.clear_alarms()
        await mon.until(lambda: any("cleared 4460" in e.text for e in mon.app.events))
        await mon.until(lambda: "no active alarm" in mon.text())


async def test_io_screen_shows_signals_with_their_numbers(tmp_path):
    def prepare(sim):
        sim.state.set_variable("IO", 1001, 0b0000_0101)

    async with monitor(tmp_path, prepare=prepare) as mon:
        await mon.show("io")
        await mon.until(lambda: "#00010-17" in mon.text())
        # General output: choose the second area with the keyboard.
        select = mon.app.panel("io").query_one("#area")
        select.focus()
        await mon.press("enter", "down", "enter")
        await mon.until(lambda: "#10010-17" in mon.text())
        line = next(l for l in mon.text().splitlines() if "#10010-17" in l)
        assert "05" in line and line.count("●1") == 2 and line.count("○0") == 6


async def test_variables_screen_pages_types_and_jump(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("variables")
        b3 = mon.sim.state.b[3]
        await mon.until(lambda: f"B003 {b3}" in " ".join(mon.text().split()))  # a Name column may sit between
        await mon.press("pagedown")
        variables = mon.app.panel("variables")  # a page is as tall as the table (named_pages.py)
        await mon.until(lambda: f"B{variables.page:03d}" in mon.text() and "B000" not in mon.text())
        await mon.jump("variables", "D012")
        d12 = mon.sim.state.d[12]
        await mon.until(lambda: f"D012 {d12}" in " ".join(mon.text().split()))
        table = mon.app.panel("variables").query_one("#var-table", DataTable)
        await mon.until(lambda: str(table.get_row_at(table.cursor_row)[0]) == "D012")


async def test_variables_screen_shows_positions_and_strings(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.jump("variables", "S000")
        await mon.until(lambda: "WELD CELL 1" in mon.text())
        await mon.jump("variables", "P001")
        await mon.until(lambda: "P001 PICK_APPROACH ROBOT (type 17)" in " ".join(mon.text().split()))


async def test_files_screen_lists_the_controller_files(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("files")
        names = [n for n in mon.sim.state.files.names() if n.upper().endswith(".JBI")]
        await mon.until(lambda: all(n in mon.text() for n in names[:5]))
        pattern = mon.app.panel("files").query_one("#pattern")
        pattern.focus()
        await mon.press("home", "ctrl+k")
        await mon.type("*.DAT")
        await mon.press("enter")
        dat = [n for n in mon.sim.state.files.names() if n.upper().endswith(".DAT")]
        await mon.until(lambda: dat[0] in mon.text() and names[0] not in mon.text())


async def test_system_screen(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("system")
        model = mon.sim.state.system_info[11][1].decode()
        await mon.until(lambda: model in mon.text())
        text = mon.text()
        assert "control power on" in text and "2019/03/22 08:15" in text
        assert "pulse axes" in text


async def test_log_screen_and_help_and_pause_and_rate(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("log")
        await mon.until(lambda: "LINK    ONLINE" in mon.text())
        await mon.press("space")
        await mon.until(lambda: "PAUSED" in mon.text().splitlines()[0])
        assert mon.app.poller.paused
        await mon.press("space")
        await mon.until(lambda: "PAUSED" not in mon.text().splitlines()[0])
        before = mon.app.poller.interval
        await mon.press("minus", "minus")
        assert mon.app.poller.interval > before
        slower = mon.app.poller.interval
        await mon.press("plus")
        assert before < mon.app.poller.interval < slower
        await mon.press("question_mark")
        await mon.until(lambda: isinstance(mon.app.screen, Help))
        assert "pause / resume polling" in mon.text()
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, Help))


async def test_tabs_are_clickable(tmp_path):
    async with monitor(tmp_path) as mon:
        tabs = mon.app.query_one("#panes", TabbedContent)
        await mon.pilot.click("#--content-tab-system")
        await mon.until(lambda: tabs.active == "system")


async def test_works_at_80x24_with_status_bar_visible(tmp_path):
    async with monitor(tmp_path, size=(80, 24), config=SimConfig.demo_preset(motion=False)) as mon:
        for screen in ("dashboard", "alarms", "io", "variables", "files", "system", "log"):
            await mon.show(screen)
            # The link word is not what this test is about: under load an answer can be late.
            await mon.until(lambda: "ONLINE" in mon.text().splitlines()[0])
            lines = mon.text().splitlines()
            assert "ONLINE" in lines[0] and "READ-ONLY" in lines[0]
            assert "PLAY REMOTE" in lines[1]
            assert "1 Dashboard" in lines[2]


async def test_io_last_page_with_an_odd_number_of_bytes_and_jump(tmp_path):
    def prepare(sim):
        sim.state.set_variable("IO", 7999, 0b1000_0001)

    async with monitor(tmp_path, prepare=prepare) as mon:
        await mon.jump("io", "#79997")  # a signal number: byte 7999, last of the auxiliary relays
        await mon.until(lambda: "#79990-97" in mon.text())
        line = next(l for l in mon.text().splitlines() if "#79990-97" in l)
        assert "81" in line and line.count("●1") == 2
        io = mon.app.panel("io")  # a page is as tall as the table (named_pages.py)
        start = lambda: 7001 + 998 // io.page * io.page  # noqa: E731
        await mon.until(lambda: f"bytes {start()}-7999 in 7001-7999" in mon.text())
        assert "auxiliary relay, read only" in mon.text()
        table = io.query_one("#io-table")
        await mon.until(lambda: table.cursor_row == 7999 - start())
