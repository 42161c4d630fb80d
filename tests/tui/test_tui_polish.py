"""The app tried as a new user at 80x24, 120x40 and 200x50 (issue 11, "every size used well"):
what a professional tool would not show, pinned on what the screen shows."""

from __future__ import annotations

from test_tui_overview import watch_rows
from test_tui_palette_and_audit import run_command
from tui_helpers import monitor


async def test_at_120x40_a_long_watched_name_is_cut_on_its_one_line_not_wrapped(tmp_path):
    # The Name column at 120 columns is 6 wide: CYCLE_MODE showed as "CYCLE_" with "MODE" on a
    # second line of the row, under the name, as if it were another row.
    async with monitor(tmp_path, size=(120, 40), watch=("B000", "D010")) as mon:
        await mon.until(lambda: mon.app.context.names, timeout=20, message="no names read")
        await mon.until(lambda: len(watch_rows(mon)) == 2 and watch_rows(mon)[0][2] != "not read yet")
        lines = mon.text().splitlines()
        at = next(i for i, line in enumerate(lines) if " B000 " in line)
        assert "CYCLE…" in lines[at], lines[at]
        assert " D010 " in lines[at + 1], lines[at:at + 2]  # the next row, on the next line
        assert "MODE" not in mon.text()


async def test_with_no_active_alarm_the_alarms_screen_says_so_across_the_table(tmp_path):
    # "no active alarm" sat under the Name column, 50 columns in, below empty Code/Sub/Time headers.
    async with monitor(tmp_path, size=(120, 40)) as mon:
        await mon.show("alarms")

        def sentence() -> str:
            lines = mon.text().splitlines()
            at = next((i for i, line in enumerate(lines) if line.strip() == "Active alarms"), None)
            return lines[at + 1] if at is not None else ""

        await mon.until(lambda: sentence().strip() == "no active alarm", message=mon.text())
        assert sentence().startswith("  no active alarm")  # where a row's first cell starts
        mon.sim.state.raise_alarm(4460, "DIVIDE BY ZERO", data=3, history=False)
        await mon.until(lambda: "Code" in sentence() and "no active alarm" not in mon.text())
        mon.sim.state.clear_alarms()
        await mon.until(lambda: sentence().strip() == "no active alarm" and "DIVIDE" not in sentence())


async def test_at_80x24_a_long_log_line_wraps_under_its_text_not_under_the_time(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        mon.app.log_event("write", "D010 = 4242 (was 5) from the Variables screen, confirmed by the "
                                   "operator; the audit trail keeps it")
        await mon.show("log")
        await mon.until(lambda: "confirmed" in mon.text())
        lines = mon.text().splitlines()
        at = next(i for i, line in enumerate(lines) if "WRITE" in line)
        indent = lines[at].index("D010")
        follow = lines[at + 1]
        assert follow[:indent].strip() == "" and follow[indent] != " ", lines[at:at + 2]
        # Drawn as wide as the log, not RichLog's 78 by default: no horizontal scrollbar at 80.
        assert not mon.app.panel("log").query_one("#events").show_horizontal_scrollbar


async def test_the_system_screen_shows_no_encoder_temperature_for_an_axis_the_robot_does_not_have(tmp_path):
    # 0x0411 answers 8 values (§5.25); a 6-axis robot's axes 7 and 8 showed "0" °C.
    async with monitor(tmp_path, size=(80, 24)) as mon:
        temps = mon.sim.state.groups[0].encoder_temperature[:6]  # R1, six axes
        await mon.show("system")
        row = lambda: next((l for l in mon.text().splitlines() if "encoder °C" in l), "")  # noqa: E731
        await mon.until(lambda: row().split()[2:] == [str(t) for t in temps], message=row())
        pulse = next(l for l in mon.text().splitlines() if "pulse axes" in l)
        assert pulse.split()[2:] == ["S", "L", "U", "R", "B", "T"]


async def test_a_history_filter_that_finds_nothing_says_so_under_the_header_not_under_name(tmp_path):
    async with monitor(tmp_path, size=(120, 40)) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "WIRE STICK" in mon.text(), message="no history read")
        await mon.press("slash")
        await mon.type("ZZZ")

        def under_header() -> str:
            lines = mon.text().splitlines()
            at = next((i for i, line in enumerate(lines) if line.split()[:2] == ["Category", "Code"]), None)
            return lines[at + 1] if at is not None else ""

        # The row under the header itself: the words elsewhere first (a repaint between two
        # screen reads on a loaded machine) made a check after the wait fail (CI-like load).
        await mon.until(lambda: under_header().startswith("  no alarms match 'ZZZ'"),
                        message="the words are not under the header")
        await mon.press("backspace", "backspace", "backspace")
        await mon.until(lambda: "WIRE STICK" in mon.text() and "match" not in mon.text())


async def test_at_80x24_the_alarms_footer_ends_with_its_keys_whole_and_the_help_names_them(tmp_path):
    # "r Alarm reset  c Error cancel  x Export CSV ..." ran off the line: "? Keys" showed as "?".
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "Active alarms" in mon.text())
        footer = mon.text().splitlines()[-1]
        assert footer.rstrip().endswith("? Keys") and "r Reset" in footer and "x Export" in footer, footer
        await mon.press("question_mark")
        await mon.until(lambda: "Alarm reset (control armed" in mon.text() and "CSV" in mon.text())


async def test_exporting_the_alarm_history_from_another_screen_says_to_open_the_alarms_screen(tmp_path):
    # From the palette on the Dashboard: "wait for it to be read" -- but the history is read only
    # while the Alarms screen is shown, so waiting never helped.
    async with monitor(tmp_path, size=(120, 40)) as mon:
        await mon.until(lambda: "Figure" in mon.text())
        await run_command(mon, "Export the alarm history")
        await mon.until(lambda: any("Open it (2), then export" in n for n in mon.notes()), message=str(mon.notes()))
        assert not (tmp_path / "downloads").exists() or not list((tmp_path / "downloads").iterdir())
        await mon.show("alarms")
        await mon.until(lambda: "WIRE STICK" in mon.text())
        await mon.press("slash")
        await mon.type("ZZZ")
        await mon.press("enter", "x")
        await mon.until(lambda: any("matches the filter. Clear it (/)" in n for n in mon.notes()), message=str(mon.notes()))


async def test_the_log_wraps_its_entries_again_when_the_terminal_grows(tmp_path):
    text = "D010 = 4242 (was 5) from the Variables screen, confirmed by the operator; the audit trail keeps it"
    async with monitor(tmp_path, size=(80, 24)) as mon:
        mon.app.log_event("write", text)
        await mon.show("log")
        await mon.until(lambda: "confirmed" in mon.text())
        assert not any(text in line for line in mon.text().splitlines())  # two lines at 80
        await mon.pilot.resize_terminal(160, 40)
        await mon.until(lambda: any(text in line for line in mon.text().splitlines()),
                        message="the entry stayed wrapped at 80 columns")
