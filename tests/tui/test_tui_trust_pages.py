"""What a screen says about its own data is true (trust2): the age of a part read less often
than every round, the I/O page label while its reads fail, the Variables page size while the
freshness header shows and hides.
"""

from __future__ import annotations

from hses_tui.tui.clock import FixedClock
from tui_helpers import monitor

from reliability.freshness import drop_commands, header


async def test_the_system_screen_between_its_5s_reads_shows_the_age_of_its_data(tmp_path):
    """Between its reads (a "nothing new" round) the bar said "data <1s old" while the hour
    meters on screen were up to 5 s old; the part must not go STALE between its reads either."""
    clock = FixedClock()  # the System screen's 5 s and the ages go by this clock only
    async with monitor(tmp_path, clock=clock) as mon:
        session = mon.app.session
        await mon.show("system")
        await mon.until(lambda: "control power on" in mon.text() and session.reading("system").ok)
        read_at = session.reading("system").at
        clock.advance(3.0)
        rounds = session.poller.rounds
        await mon.until(lambda: session.poller.rounds >= rounds + 3)  # rounds that read nothing new
        await mon.until(lambda: "data 3.0s old" in mon.bar(), message=f"the bar: {mon.bar()!r}")
        assert session.reading("system").at == read_at
        assert "STALE" not in mon.bar() and header(mon, "system") == ""
        assert not mon.app.panel("system").has_class("-stale-part")
        clock.advance(2.5)  # past its 5 s: read again, the age is the new read's
        await mon.until(lambda: "data <1s old" in mon.bar() and session.reading("system").at > read_at,
                        message=f"the bar: {mon.bar()!r}")


IO_READ = 0x300  # the plural I/O read (PROTOCOL.md §6); one byte alone is 0x78


def io_label(mon) -> str:
    return str(mon.app.panel("io").query_one("#io-range").content)


async def test_an_io_page_not_read_yet_is_not_labelled_as_the_rows_shown(tmp_path):
    """PgDn while the I/O reads fail: the label said "bytes 21-40" above the (dimmed) rows of
    bytes 1-20. The label must say what the rows are."""
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("io")
        panel = mon.app.panel("io")
        await mon.until(lambda: "#00010-17" in mon.text() and not panel._kept_rows)
        first, page = min(panel.values), panel.page
        shown = f"bytes {first}-{first + page - 1}"
        assert io_label(mon).startswith(shown)
        with drop_commands(mon.sim, {IO_READ, 0x78}):
            await mon.press("pagedown")
            await mon.until(lambda: "no answer" in header(mon, "io"), message=f"the header: {header(mon, 'io')!r}")
            # The header's line may refit the page (named_pages.py): the range asked is the panel's.
            start, last = panel.start, panel.start + panel.page - 1
            assert start > first and min(panel.values) == first  # the old rows stay, dimmed
            label = io_label(mon)
            assert label.startswith(f"{shown} shown"), label
            assert f"{start}-{last} not read yet" in label, label
            assert f"bytes {start}-" not in label, label
        # Answered: the label is the rows' range again (a refit may have moved the page since).
        await mon.until(lambda: not panel._kept_rows and header(mon, "io") == ""
                        and io_label(mon).startswith(f"bytes {min(panel.values)}-{max(panel.values)} in"),
                        message=f"the label: {io_label(mon)!r}")


async def test_the_variables_page_keeps_its_size_while_the_header_shows_and_hides(tmp_path):
    """The page follows the table's height: the STALE header's line took a row from the table, so
    the page went 16 -> 15 -> 16 rows as a part went stale and fresh, the table jumped by a row
    and another range was asked. Now the header takes the blank line under the screen's bar."""
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("variables")
        panel = mon.app.panel("variables")
        await mon.until(lambda: len(panel.values) == panel.page and not panel._kept_rows)
        page = panel.page
        last = f"B{page - 1:03d}"
        def row_shown() -> bool:  # the page's last row on screen (not the header's "B000-B015")
            return any(line.split()[:1] == [last] for line in mon.text().splitlines())

        assert page >= 15 and row_shown()  # 80x24: the table's whole height, as before
        with drop_commands(mon.sim, {0x302}) as dropped:  # the plural B read
            await mon.until(lambda: "no answer" in header(mon, "variables"))
            count = dropped["seen"]
            await mon.until(lambda: dropped["seen"] >= count + 2)  # rounds with the header shown
            assert panel.page == page and panel.start == 0, (panel.page, panel.start)
            assert f"B000-B{page - 1:03d}" in header(mon, "variables"), header(mon, "variables")
            assert row_shown()  # the page's last row is still on screen, dimmed
        await mon.until(lambda: header(mon, "variables") == "" and not panel.has_class("-stale-part"))
        await mon.until(lambda: len(panel.values) == page and not panel._kept_rows)
        assert panel.page == page and row_shown()


async def test_an_answer_of_the_page_size_before_a_refit_is_not_shown_under_the_new_label(tmp_path):
    """The first page is read before the table is laid out (16 rows), then the table fits 15:
    the 16-row answer, same start, was shown under the label "bytes 1-15" (seen under load).
    An answer whose size is not the page asked is dropped, as one for a page left."""
    from hses_tui.protocol import VarType
    from hses_tui.tui.screens.page_reads import IOPage, VariablePage

    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("io")
        io = mon.app.panel("io")
        await mon.until(lambda: len(io.values) == io.page and not io._kept_rows)
        before, label = dict(io.values), io_label(mon)
        io.show(IOPage(io.area.name, io.start, [0xFF] * (io.page + 1)))  # the size before a refit
        await mon.pilot.pause()
        assert io.values == before and io_label(mon) == label, (len(io.values), io_label(mon))
        await mon.show("variables")
        var = mon.app.panel("variables")
        await mon.until(lambda: len(var.values) == var.page and not var._kept_rows)
        before = dict(var.values)
        var.show(VariablePage(VarType.B, var.start, [7] * (var.page + 1)))
        await mon.pilot.pause()
        assert var.values == before, len(var.values)
