"""The Files screen's preview of a long job: the whole job, scrolled by keys, only the rows on
screen rendered (widgets/file_preview.py). d970e4a cut the preview to 200 lines because one
Static rendered all 9,000 at every repaint; the Line API renders what is on screen."""

from __future__ import annotations

from typing import Any

from textual import events
from textual.widgets import DataTable

from hses_tui.tui.widgets.file_preview import FilePreview
from test_tui_files import select_file
from tui_helpers import Monitor, monitor

LAST = 9_000  # MOVJ lines: NOP is line 0, END is LAST + 1


def long_job() -> bytes:
    """A 9,000-instruction job with position data (not shown) and a comment carrying an ESC."""
    lines = ["/JOB", "//NAME LONG", "//POS", "///NPOS 1,0,0,0,0,0", "C00000=0,0,0,0,0,0",
             "//INST", "///DATE 2024/05/14 08:30", "NOP"]
    lines += [f"MOVJ C{n:05d} VJ=10.00" for n in range(LAST - 1)]
    lines += ["'\x1b[2Jcleared", "END"]
    return ("\r\n".join(lines) + "\r\n").encode("ascii")


async def preview_of_long_job(mon: Monitor) -> Any:
    await select_file(mon, "LONG.JBI")
    panel = mon.app.panel("files")
    await mon.until(lambda: "LONG.JBI  " in mon.text() and "//NAME LONG" in mon.text(), 30,
                    message="the job was never previewed")
    return panel.query_one("#preview")


def put_long_job(sim) -> None:
    sim.state.files.put("LONG.JBI", long_job())


async def test_end_shows_the_last_lines_of_a_9000_line_job(tmp_path):
    async with monitor(tmp_path, prepare=put_long_job) as mon:
        preview = await preview_of_long_job(mon)
        await mon.press("tab", "end")  # from the list into the preview, to its end
        await mon.until(lambda: f"{LAST + 1} END" in mon.text(), message=mon.text())
        assert mon.app.focused is preview, mon.app.focused
        assert preview.virtual_size.height == LAST + 3  # the //NAME row, NOP .. END
        shown = mon.text()
        assert f"{LAST - 1} MOVJ C{LAST - 2:05d} VJ=10.00" in shown
        assert "more lines" not in shown
        # The controller's ESC reaches the screen as a symbol, never as itself.
        line = next(row for row in shown.splitlines() if "cleared" in row)
        assert "\x1b" not in line and f"{LAST} '" in line, repr(line)
        await mon.press("home")
        await mon.until(lambda: "//NAME LONG   ///DATE 2024/05/14 08:30" in mon.text(), message=mon.text())
        assert "   1 MOVJ C00000" in mon.text()  # numbers right-aligned to END's 4 digits
        await mon.press("pagedown")
        await mon.until(lambda: preview.scroll_offset.y >= preview.size.height - 1)
        row = preview.scroll_offset.y  # row 0 is //NAME: row n is line n - 1
        await mon.until(lambda: f"{row - 1:>4} MOVJ C{row - 2:05d}" in mon.text(), message=mon.text())
        await mon.press("down")
        await mon.until(lambda: preview.scroll_offset.y == row + 1)
        # The mouse wheel (the event as the terminal's wheel sends it to the widget under it).
        preview.post_message(events.MouseScrollDown(preview, 1, 1, 0, 1, 0, False, False, False))
        await mon.until(lambda: preview.scroll_offset.y > row + 1)
        await mon.press("shift+tab")  # back to the list: its keys are the list's again
        await mon.until(lambda: mon.app.focused is mon.app.panel("files").query_one("#file-table"))


async def test_a_restyle_renders_only_the_rows_on_screen(tmp_path):
    # The STALE dimming restyles the preview (its rows are painted again, dimmed): the rows on
    # screen are painted from their cache, not the 9,000 of the job rendered again; a new theme
    # (a new style: the rows' key) renders the rows on screen, nothing more.
    async with monitor(tmp_path, prepare=put_long_job) as mon:
        preview = await preview_of_long_job(mon)
        assert isinstance(preview, FilePreview), f"{preview}: every line rendered at each repaint"
        painted: list[int] = []
        rendered: list[int] = []
        render_line, render_row = preview.render_line, preview._render_row

        def counted_line(y):
            painted.append(y)
            return render_line(y)

        def counted_row(row, width, style):
            rendered.append(row)
            return render_row(row, width, style)

        preview.render_line, preview._render_row = counted_line, counted_row
        height = preview.size.height
        mon.app.panel("files").query_one("#preview-box").add_class("-stale-part")
        await mon.until(lambda: preview.opacity < 1 and len(painted) >= height,
                        message=f"{len(painted)} rows painted")
        assert len(rendered) <= height + 2, (len(rendered), height)
        before = preview.rich_style
        mon.app.theme = "textual-light" if mon.app.theme != "textual-light" else "textual-dark"
        await mon.until(lambda: preview.rich_style != before and len(rendered) >= height,
                        message=f"{len(rendered)} rows rendered")
        for _ in range(3):  # a few more frames: nothing more to render
            await mon.pilot.pause()
        assert len(rendered) <= 2 * height + 2, (len(rendered), height)
        assert set(rendered) <= set(range(height)), sorted(set(rendered))


async def test_a_file_that_is_no_job_is_shown_as_its_text(tmp_path):
    text = "".join(f"NOTE {n} \x07bell\r\n" for n in range(3_000)).encode("ascii")
    async with monitor(tmp_path, prepare=lambda sim: sim.state.files.put("NOTES.JBI", text)) as mon:
        await select_file(mon, "NOTES.JBI")
        panel = mon.app.panel("files")
        await mon.until(lambda: "NOTES.JBI  " in mon.text(), 30, message="never previewed")
        preview = panel.query_one("#preview", FilePreview)
        await mon.until(lambda: "NOTE 0 " in mon.text(), message=mon.text())
        assert preview.virtual_size.height == 3_000  # no header, no numbers: the text as it is
        await mon.press("tab", "end")
        await mon.until(lambda: "NOTE 2999 " in mon.text(), message=mon.text())
        assert "\x07" not in mon.text() and "bell" in mon.text()


async def test_a_file_beyond_the_preview_limit_says_what_is_left_out(tmp_path, monkeypatch):
    from hses_tui.tui.screens import files

    monkeypatch.setattr(files, "PREVIEW_LIMIT", 4_000)
    async with monitor(tmp_path, prepare=put_long_job) as mon:
        preview = await preview_of_long_job(mon)
        size = len(long_job())
        await mon.press("tab", "end")
        await mon.until(lambda: f"... 4,000 of {size:,} bytes shown;" in mon.text()
                        and "d downloads the whole file" in mon.text(), message=mon.text())
        assert preview.virtual_size.height < 200 and f"{LAST + 1} END" not in mon.text()


async def test_a_job_selected_while_the_apps_own_names_are_read_is_previewed(tmp_path):
    # The app's own reads (name files, the running job) give way to the operator's preview
    # (context.operators, passing): the screen refused it as if the operator's transfer ran
    # ("no preview while a transfer runs"), seen when the start's name files were still coming.
    from hses_tui.sim import Faults, SimConfig

    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0)) as mon:
        context, client = mon.app.context, mon.app.client
        await mon.show("files")
        panel = mon.app.panel("files")
        await mon.until(lambda: "TEST.JBI" in panel.names, 30)
        await mon.until(lambda: context._in_transfer and client.transferring, 30,
                        message="the app's own name files never on the port")
        table = panel.query_one("#file-table", DataTable)
        table.focus()
        table.move_cursor(row=panel.names.index("TEST.JBI"))
        await mon.until(lambda: "//NAME TEST" in mon.text(), 30, message="the job was never previewed")
        assert "no preview while a transfer runs" not in mon.text()
