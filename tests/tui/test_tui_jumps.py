"""A jump lands on the address asked, whatever comes between it and the page's rows: the rows
arriving, a refit of the page (rows of positions are taller), a resize before the answer; a
watched value moved keeps the cursor.

What a key acts on (e, Enter, t, w) is looked at right after each answer is shown, before the app
refreshes the screen again: that is when the cursor sat on row 0 (a jump to P001 opened P000)."""

from __future__ import annotations

from typing import Any

from textual.widgets import DataTable

from hses_tui.protocol import Address, VarType
from hses_tui.sim import SimConfig
from hses_tui.tui.screens.editor import VariableEditor
from hses_tui.tui.widgets.watch_list import WatchList
from tui_helpers import Monitor, monitor


def record_after_each_answer(panel: Any, look: Any, wanted: Any) -> list[Any]:
    """``look()`` right after each answer the panel shows that is ``wanted(answer)`` (what a key
    handled then acts on); only answers for the page asked (others are dropped)."""
    seen: list[Any] = []
    show = panel.show

    def showing(data: Any) -> None:
        show(data)
        if wanted(data) and data.start == panel.start:
            seen.append(look())

    panel.show = showing
    return seen


def byte_under_cursor(panel: Any) -> int | None:
    """The I/O byte of the row the cursor is on (its key: b<byte>)."""
    table = panel.query_one("#io-table", DataTable)
    return int(str(table.ordered_rows[table.cursor_row].key.value)[1:]) if table.row_count else None


def rows_of(mon: Monitor, panel_id: str, table_id: str) -> list[str]:
    table = mon.app.panel(panel_id).query_one(table_id, DataTable)
    return [str(row.key.value) for row in table.ordered_rows]


async def test_a_jump_to_a_position_lands_on_it_when_its_rows_come_and_when_the_page_is_refitted(tmp_path):
    # 100x30: the first page of positions is read 1 line a row; its rows are 2 lines tall, so
    # the page is refitted and read again (fewer rows): two answers, two rebuilt tables.
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.show("variables")
        panel = mon.app.panel("variables")
        await mon.until(lambda: rows_of(mon, "variables", "#var-table")[:1] == ["B000"])
        seen = record_after_each_answer(panel, panel.selected, lambda page: page.var is VarType.P)
        await mon.jump("variables", "P001")
        # Settled: the refitted page (rows 2 lines tall) is shown and has been answered twice.
        await mon.until(lambda: panel.row_lines > 1 and len(rows_of(mon, "variables", "#var-table")) == panel.page
                        and len(seen) >= 3, message="the refitted page of positions never came")
        assert set(seen) == {Address(VarType.P, 1)}, f"a key right after an answer acted on {seen}"
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor))
        assert "Edit P001" in mon.text(), mon.text()


async def test_a_resize_between_a_jump_and_its_rows_keeps_the_jumps_variable(tmp_path):
    # f442777: the refit took the emptied table's cursor (row 0): a jump to D021 landed on D000.
    # The controller is silent from before the jump until the page is refitted: the rows come after.
    async with monitor(tmp_path, size=(100, 30)) as mon:
        await mon.show("variables")
        panel = mon.app.panel("variables")
        await mon.until(lambda: rows_of(mon, "variables", "#var-table")[:1] == ["B000"])
        page = panel.page
        assert page > 20, page  # D020 is on the first page before the resize...
        mon.sim.silent = True
        await mon.jump("variables", "D021")
        await mon.until(lambda: panel.var is VarType.D and not rows_of(mon, "variables", "#var-table"))
        await mon.pilot.resize_terminal(100, 18)
        await mon.until(lambda: panel.page < page, message="the page was never refitted")
        assert panel.page <= 21 and 21 % panel.page  # ... and not on the first one, nor on its row 0
        seen = record_after_each_answer(panel, panel.selected, lambda page: page.var is VarType.D)
        mon.sim.silent = False
        await mon.until(lambda: seen, message="the page was never read again")
        assert rows_of(mon, "variables", "#var-table")[0] == f"D{panel.start:03d}"
        await mon.until(lambda: panel.selected() == Address(VarType.D, 21),
                        message="the jump to D021 did not land on it")  # before f442777: D000
        assert seen[0] == Address(VarType.D, 21), f"right after the rows came, a key acted on {seen[0]}"


async def test_an_io_jump_lands_on_the_byte_asked_on_a_new_page_and_on_the_page_shown(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("io")
        panel = mon.app.panel("io")
        await mon.until(lambda: len(rows_of(mon, "io", "#io-table")) == panel.page)
        table = panel.query_one("#io-table", DataTable)
        table.focus()
        await mon.press("down", "down", "down")  # the cursor off the first row
        await mon.until(lambda: byte_under_cursor(panel) == panel.start + 3)
        # A byte on the first row of another page: the cursor must not stay on its row 3.
        target = panel.start + 2 * panel.page
        seen = record_after_each_answer(panel, lambda: byte_under_cursor(panel), lambda page: page.start == target)
        await mon.jump("io", str(target))
        await mon.until(lambda: len(seen) >= 2, message="the new page never came (twice)")
        # Right after its rows came, and after the screen was refreshed (the next answer).
        assert seen[:2] == [target, target], f"the jump to byte {target} landed on bytes {seen}"
        # A byte on the page shown: the cursor goes there (no new rows to wait for).
        await mon.jump("io", str(target + 4))
        await mon.until(lambda: byte_under_cursor(panel) == target + 4, message="the cursor never moved")
        before = len(seen)  # and the answers after it keep it there
        await mon.until(lambda: len(seen) >= before + 2)
        assert seen[before:] == [target + 4] * (len(seen) - before), seen


async def test_a_watched_value_moved_down_keeps_the_cursor_on_it_at_once(tmp_path):
    # The rows are redrawn at the move; the cursor followed only after a refresh: a d pressed in
    # between removed the value that took the old row.
    async with monitor(tmp_path, size=(120, 40), watch=("B000", "D010", "I003")) as mon:
        watch = mon.app.panel("dashboard").query_one(WatchList)
        table = watch.query_one("#watch-table", DataTable)
        await mon.until(lambda: [str(row.key.value) for row in table.ordered_rows] == ["B000", "D010", "I003"])
        table.focus()
        await mon.until(lambda: str(watch.selected()) == "B000")
        watch.move_selected(1)  # what shift+down does
        assert [str(i) for i in watch.items] == ["D010", "B000", "I003"]
        assert str(watch.selected()) == "B000", f"right after the move, d would remove {watch.selected()}"
        await mon.press("d")
        await mon.until(lambda: [str(i) for i in watch.items] == ["D010", "I003"])


async def test_the_highlighted_controller_stays_highlighted_at_once_when_an_alarm_moves_it_up(tmp_path):
    # The overview's rows are rebuilt in the new order with the cursor on the old row's index
    # (another controller): Enter in between opened that one. Looked at right after each repaint.
    from test_tui_fleet import fleet_monitor, order

    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 3) as (mon, sims):
        overview = mon.app.overview
        await mon.until(lambda: order(mon) == ["cell-1", "cell-2", "cell-3"])
        overview.highlight("cell-3")
        overview.focus_main()
        assert overview.highlighted == "cell-3"
        seen: list[Any] = []
        show = overview.show

        def showing(rows: Any, armed: str) -> None:
            show(rows, armed)
            seen.append((order(mon)[0], overview.highlighted))

        overview.show = showing
        sims[2].sim.state.raise_alarm(1234, "FLEET TEST ALARM", data=1)
        await mon.until(lambda: order(mon)[0] == "cell-3" and len(seen) >= 2, message="cell-3 never moved up")
        assert {highlighted for _, highlighted in seen} == {"cell-3"}, seen


async def test_the_highlighted_file_stays_highlighted_when_the_list_read_again_has_one_less_before_it(tmp_path):
    # The list's rows are keyed by their place: one file gone before the highlighted one, and the
    # cursor (kept by index) was on the next file, previewed, and d downloaded that one.
    async with monitor(tmp_path) as mon:
        await mon.show("files")
        panel = mon.app.panel("files")
        await mon.until(lambda: len(panel.names) >= 3, message="the file list never came")
        table = panel.query_one("#file-table", DataTable)
        table.focus()
        await mon.press("down", "down")
        await mon.until(lambda: panel.selected() == panel.names[2])
        chosen, gone = panel.names[2], panel.names[0]
        seen: list[Any] = []
        show_names = panel.show_names

        def showing(names: list[str], pattern: str) -> None:
            show_names(names, pattern)
            seen.append(panel.selected())

        panel.show_names = showing
        assert mon.sim.state.files.delete(gone)
        await mon.press("r")
        await mon.until(lambda: seen and gone not in panel.names, message="the list was never read again")
        assert seen == [chosen], f"{chosen} was highlighted; after the list came: {seen}"


async def test_a_refit_page_keeps_the_cursor_where_the_operator_moved_it_meanwhile(tmp_path):
    # The refit's rows came after the operator moved: they put the cursor back where it was at
    # the refit (test_read_only_refuses_every_write_path's t landed on no signal so).
    async with monitor(tmp_path, size=(100, 30)) as mon:
        await mon.show("io")
        panel = mon.app.panel("io")
        await mon.until(lambda: len(rows_of(mon, "io", "#io-table")) == panel.page)
        table = panel.query_one("#io-table", DataTable)
        table.focus()
        page = panel.page
        mon.sim.silent = True  # the refitted page is answered after the moves below
        await mon.pilot.resize_terminal(100, 24)
        await mon.until(lambda: panel.page < page, message="the page was never refitted")
        await mon.press("down", "right", "right", "right", "right")  # row 1, bit 1
        await mon.until(lambda: table.cursor_coordinate == (1, 4))
        moved = byte_under_cursor(panel)
        seen = record_after_each_answer(panel, lambda: (byte_under_cursor(panel), table.cursor_column),
                                        lambda page: True)
        mon.sim.silent = False
        await mon.until(lambda: seen, message="the page was never read again")
        assert seen[0] == (moved, 4), f"the operator's cursor on byte {moved}, bit 1 went to {seen[0]}"
