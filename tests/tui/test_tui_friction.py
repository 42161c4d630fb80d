"""What a new user met when trying the app in a terminal (issue 11 part 7, the tryout at 80x24):
each pinned by a pilot test on the real app and simulator, asserting what the screen shows."""

from __future__ import annotations

import re

from textual.widgets import Input

from hses_tui.sim import Faults, SimConfig
from hses_tui.tui.screens.dialogs import Confirm
from hses_tui.tui.screens.editor import VariableEditor
from hses_tui.tui.screens.help import Help
from hses_tui.tui.screens.picker import FilePicker
from reliability.controller import big_job
from test_tui_files import pick_for_upload
from tui_helpers import monitor


def lines_fit(text: str, width: int) -> bool:
    return all(len(line) <= width for line in text.splitlines())


async def test_at_80_columns_the_files_screen_says_whole_when_nothing_matches(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("files")
        panel = mon.app.panel("files")
        await mon.until(lambda: panel.names)
        panel.query_one("#pattern", Input).focus()
        await mon.press("home", "ctrl+k")
        await mon.type("NOSUCHJOB")
        await mon.press("enter")
        await mon.until(lambda: "nothing matches NOSUCHJOB" in mon.text())
        # The whole sentence, with what to do, is on screen (it ran off the bar at "on the").
        flat = " ".join(mon.text().split())
        assert "the controller has 10 *.JBI file(s). / changes the filter" in flat, mon.text()
        assert lines_fit(mon.text(), 80)


async def test_a_cancelled_upload_says_cancelled_and_that_nothing_was_left(tmp_path):
    local = tmp_path / "downloads" / "BIG.JBI"
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0),
                       prepare=lambda sim: sim.state.set_mode("TEACH", remote=True),  # a YRC1000 loads in TEACH
                       allow_writes=True) as mon:
        local.write_bytes(big_job(2_000_000))  # thousands of blocks: seconds to cancel in
        client = mon.app.client
        await pick_for_upload(mon, local)
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: client.transferring)
        await mon.press("escape")
        # The operator's transfer is over (the background's name files may start theirs now).
        await mon.until(lambda: not mon.app.busy)
        await mon.until(lambda: "upload BIG.JBI: cancelled; nothing was left on the controller" in mon.text())
        assert "failed" not in mon.text()
        assert mon.sim.state.files.get("BIG.JBI") is None
        # The toast (title "Cancelled") says it too, once, never "transfer failed: ... cancelled" (trust2).
        await mon.until(lambda: any(n.startswith("upload BIG.JBI") for n in mon.notes()), message=str(mon.notes()))
        toast = next(n for n in mon.notes() if n.startswith("upload BIG.JBI"))
        assert "failed" not in toast, toast
        assert toast.startswith("upload BIG.JBI: cancelled by the operator"), toast
        assert "the controller did not store the file" in toast, toast
        assert toast.count("BIG.JBI") == 1, toast  # not "upload BIG.JBI: ... upload BIG.JBI: ..."


async def test_the_upload_picker_takes_a_typed_path_at_once(tmp_path):
    job = b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\n///ATTR SC,RW\r\nNOP\r\nEND\r\n"
    async with monitor(tmp_path, allow_writes=True) as mon:
        (tmp_path / "downloads" / "NEWJOB.JBI").write_bytes(job)
        await mon.show("files")
        await mon.until(lambda: mon.app.panel("files").names)
        await mon.press("u")
        await mon.until(lambda: isinstance(mon.app.screen, FilePicker))
        await mon.type("NEWJOB.JBI")  # no click, no Tab: the keys go to the path field
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm), message="the typed path went elsewhere")
        assert "NEWJOB.JBI" in mon.text()


async def test_enter_on_an_empty_value_says_what_to_type_and_keeps_the_editor(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.jump("variables", "I005")
        panel = mon.app.panel("variables")
        await mon.until(lambda: str(panel.selected()) == "I005" and 5 in panel.values)
        await mon.press("e")
        editor = await mon.until(lambda: isinstance(mon.app.screen, VariableEditor) and mon.app.screen)
        editor.query_one("#value", Input).value = ""
        await mon.press("enter")
        await mon.until(lambda: "Type a whole number from -32768 to 32767" in mon.text(), message="no rule said")
        assert "''" not in mon.text() and mon.app.screen is editor  # still open, for the value
        assert mon.sim.counters.writes == []


async def test_the_help_names_each_palette_command_once(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.press("question_mark")
        await mon.until(lambda: isinstance(mon.app.screen, Help))
        await mon.until(lambda: "ctrl+p" in mon.text())
        lines = mon.text().splitlines()
        start = next(i for i, line in enumerate(lines) if "ctrl+p" in line)
        entry = " ".join(lines[start:start + 3]).split("? / F1")[0]
        words = [w.strip(",:") for w in entry.split()]
        assert words.count("control") == 1, entry


async def test_the_demo_fleet_at_80_columns_scrolls_nothing_sideways_and_names_a_model_once(tmp_path):
    from hses_tui.config import Settings
    from hses_tui.tui.fleet import FleetApp
    from tui_helpers import Monitor

    settings = Settings(demo=True, interval=0.25, timeout=0.2, retries=1, log_dir=tmp_path / "log",
                        download_dir=tmp_path)
    app = FleetApp([settings], demo=3)
    async with app.run_test(size=(80, 24)) as pilot:
        mon = Monitor(app, pilot, sim=None)  # type: ignore[arg-type]
        await mon.until(lambda: "4107" in mon.text() and "OFFLINE" in mon.text())
        table = app.overview.table
        # Every column is whole on screen: no horizontal scrollbar (its thumb was a stray "▍").
        assert table.virtual_size.width <= table.scrollable_content_region.width, table.virtual_size
        assert "▍" not in mon.text() and lines_fit(mon.text(), 80)
        header = mon.text().splitlines()[4]
        assert header.split() == [c for c in app.overview._order for c in c.split()], header
        app.overview.highlight("demo-02 YRC1000MICRO")
        await mon.press("enter")
        await mon.until(lambda: not app.overview_shown and "demo-02" in mon.bar())
        # The model is detected (the bar would add it now), then painted.
        await mon.until(lambda: getattr(app.session.info, "family", "?") == "YRC1000micro" and "ONLINE" in mon.bar())
        await pilot.pause()
        assert mon.bar().upper().count("YRC1000MICRO") == 1, mon.bar()


def _table_rows_on_screen(mon, first: str) -> int:
    """How many table rows the screen shows, from the header line that starts with ``first``."""
    lines = mon.text().splitlines()
    top = next(i for i, line in enumerate(lines) if line.strip().startswith(first))
    rows = 0
    for line in lines[top + 1:]:
        if not re.match(r"(#\d{5}-\d\d|[A-Z]{1,2}\d{3})\s", line.strip()):
            break
        rows += 1
    return rows


async def test_the_io_page_fills_the_height_with_whole_rows_and_its_header_fits(tmp_path):
    # 80x24: the page read 16 bytes and showed 14 (a horizontal scrollbar and the signal line
    # took the rest), the Names column and "writable" ran off the right edge.
    for size in ((80, 24), (100, 30), (120, 40)):
        async with monitor(tmp_path, size=size) as mon:
            await mon.jump("io", "2701")
            io = mon.app.panel("io")
            await mon.until(lambda: f"bytes 2701-{2700 + io.page} in 2701-2956" in mon.text()
                            and len(io.values) == io.page and f"#{(2700 + io.page) * 10:05d}" in mon.text(),
                            message=f"{size}: the page is not all on screen")
            table = io.query_one("#io-table")
            assert table.virtual_size.width <= table.scrollable_content_region.width, size  # nothing sideways
            assert table.virtual_size.height <= table.scrollable_content_region.height, size  # all rows whole
            assert _table_rows_on_screen(mon, "Signals") == io.page, size
            assert table.scrollable_content_region.height - io.page <= 1, size  # no empty rows left (header)
            assert "network input, writable" in mon.text() and "Names" in mon.text()
            assert lines_fit(mon.text(), size[0])


async def test_the_variables_page_fills_the_height_with_whole_rows(tmp_path):
    for size in ((80, 24), (100, 30), (120, 40)):
        async with monitor(tmp_path, size=size) as mon:
            await mon.show("variables")
            panel = mon.app.panel("variables")
            table = panel.query_one("#var-table")
            await mon.until(lambda: len(panel.values) == panel.page
                            and f"B{panel.page - 1:03d}" in mon.text()
                            and table.scrollable_content_region.height - panel.page <= 1,
                            message=f"{size}: the page does not fill the table")
            assert _table_rows_on_screen(mon, "Address") == panel.page, size
            assert f"B000-B{panel.page - 1:03d} of 100" in mon.text()


async def test_the_help_says_the_page_keys_once(tmp_path):
    async with monitor(tmp_path, size=(100, 40)) as mon:
        await mon.show("variables")
        await mon.press("question_mark")
        await mon.until(lambda: isinstance(mon.app.screen, Help) and "Variables screen" in mon.text())
        page_lines = [line for line in mon.text().splitlines()[:-1] if "PgUp" in line]  # not the footer
        assert len(page_lines) == 1 and "previous / next page" in page_lines[0], page_lines


async def test_the_trends_view_at_80_columns_says_how_to_leave_and_counts_its_samples(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("dashboard")
        await mon.press("v")
        await mon.until(lambda: "Trends:" in mon.text() and "samples" in mon.text(), message="no samples")
        flat = " ".join(mon.text().split())
        assert "Esc: back" in flat and lines_fit(mon.text(), 80), mon.text()


async def test_after_a_download_the_preview_says_the_local_copy_is_the_same(tmp_path):
    from test_tui_files import select_file

    async with monitor(tmp_path) as mon:
        await select_file(mon, "TEST.JBI")
        await mon.until(lambda: "no local copy in the download folder" in mon.text())
        await mon.press("d")
        await mon.until(lambda: (tmp_path / "downloads" / "TEST.JBI").exists())
        await mon.until(lambda: "local copy: the same" in mon.text(), message="the comparison was not said again")


async def test_at_80x24_a_page_of_positions_is_all_on_screen_and_the_editor_opens_quiet(tmp_path):
    async with monitor(tmp_path, size=(80, 24), allow_writes=True) as mon:
        await mon.jump("variables", "P001")
        panel = mon.app.panel("variables")
        table = panel.query_one("#var-table")
        # A position wraps onto 2 lines here: a page is as many positions as fit, all of them whole.
        await mon.until(lambda: panel.row_lines > 1 and len(panel.values) == panel.page
                        and table.virtual_size.height <= table.scrollable_content_region.height
                        and f"P{panel.start + panel.page - 1:03d}" in mon.text(),
                        message="the page of positions runs below the screen")
        await mon.until(lambda: str(panel.selected()) == "P001")
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor) and "Frame" in mon.text())
        assert "Back to" not in mon.text() and "cleared" not in mon.text()  # nothing was switched
        await mon.press("escape")
        await mon.jump("variables", "B000")  # one line a row again: the page grows back
        await mon.until(lambda: panel.row_lines == 1 and len(panel.values) == panel.page
                        and table.scrollable_content_region.height - panel.page <= 1)


async def test_the_io_filter_names_no_area_for_its_mixed_rows(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("io")
        io = mon.app.panel("io")
        await mon.until(lambda: io.names is not None and "general input, read only" in mon.text())
        await mon.press("slash")
        await mon.type("CLAMP")
        await mon.until(lambda: "bytes named *CLAMP*" in mon.text() and len(io.values) >= 2)
        io.query_one("#io-table").move_cursor(row=0, column=0)  # the Signals column: no signal
        await mon.until(lambda: io.selected_signal() is None)
        await mon.pilot.pause()
        assert "general input, read only" not in mon.text()  # the rows come from two areas
