"""Values are never cut off (issue 10, item 4): the widest value of each type, written straight
into the simulator while its page is on screen, is shown whole; at 80 columns a position that
cannot fit on one line wraps inside its row, nothing runs off the right edge. 127.0.0.1 only.
"""

from __future__ import annotations

import re

from textual.widgets import DataTable
from tui_helpers import monitor

from hses_tui.sim import SimConfig

WIDEST_P = (17, 255, 63, 63, 0, -2**31, -2**31, -2**31, -2**31, -2**31, -2**31, -2**31, -2**31)
WIDEST_BP = (16, -2**31, -2**31, -2**31, -2**31, -2**31, -2**31, -2**31, -2**31)


def _table(mon):
    return mon.app.panel("variables").query_one("#var-table", DataTable)


def _fits(mon) -> None:
    """Nothing beyond the right edge: every screen line fits, the table needs no horizontal scroll."""
    width = mon.app.size.width
    assert all(len(line) <= width for line in mon.text().splitlines())
    table = _table(mon)
    assert table.virtual_size.width <= table.scrollable_content_region.width, (table.virtual_size, table.size)


def _row_shows(mon, address: str, value: str) -> bool:
    """The row of ``address`` shows ``value`` whole (after the controller's name, when it has one)."""
    return any(re.fullmatch(rf"{address}(?:\s+\S+)?\s+{re.escape(value)}", line.strip())
               for line in mon.text().splitlines())


async def _grows(mon, address: str, start, widest, shown: str) -> None:
    var, index = re.match(r"([A-Z]+)(\d+)", address).groups()
    mon.sim.state.set_variable(var, int(index), start)
    await mon.jump("variables", address)
    await mon.until(lambda: _row_shows(mon, address, str(start)), message=f"{address} never shown")
    mon.sim.state.set_variable(var, int(index), widest)  # from outside the app
    await mon.until(lambda: _row_shows(mon, address, shown), message=f"{address} = {shown} not shown whole")
    _fits(mon)


async def test_scalar_values_that_grow_to_their_widest_are_shown_whole_at_80_columns(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await _grows(mon, "I000", 5, -32768, "-32768")
        await _grows(mon, "D000", 5, -2**31, "-2147483648")
        await _grows(mon, "B000", 5, 255, "255")
        await _grows(mon, "R000", 5, -3.4028234e38, "-3.40282e+38")
        width = mon.app.client.s_width
        await _grows(mon, "S000", "AB", "W" * width, "W" * width)
        await _grows(mon, "M000", 5, 65535, "65535")


async def test_positions_at_80_columns_wrap_inside_their_row_and_lose_nothing(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        for address, value in (("P003", WIDEST_P), ("BP001", WIDEST_BP), ("EX001", (0, *WIDEST_BP[1:]))):
            var, index = re.match(r"([A-Z]+)(\d+)", address).groups()
            mon.sim.state.set_variable(var, int(index), value)
            await mon.jump("variables", address)
            panel = mon.app.panel("variables")
            await mon.until(lambda: int(index) in panel.values and panel.values[int(index)] is not None
                            and "2147483" in mon.text(), message=f"{address} never shown")
            from hses_tui.tui.values import show_value

            expected = show_value(panel.values[int(index)]).split()
            shown = " ".join(mon.text().split())
            at = shown.index(address)
            # Every word of the value, in order, after its address: wrapped, not cut.
            for word in expected:
                found = shown.find(word, at)
                assert found >= 0, (word, shown[at:at + 300])
                at = found + len(word)
            row = _table(mon).rows[address]
            assert row.height >= 2
            _fits(mon)


async def test_a_long_alarm_name_and_sub_code_are_shown_whole_at_80_columns(tmp_path):
    name = "WIRE STICK AT TORCH 1 (ARC OFF!)"
    assert len(name) == 32
    async with monitor(tmp_path, size=(80, 24), config=SimConfig(motion=False)) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "Active alarms" in mon.text())
        mon.sim.state.raise_alarm(4107, "SHORT", data=8, type=3, sub_info="[SV#1234567890A]")
        await mon.until(lambda: "SHORT" in mon.text(), message="the first alarm never shown")
        mon.sim.state.raise_alarm(4321, name, data=65535, type=9, sub_info="")
        await mon.until(lambda: "OFF!)" in mon.text(), message="the long name never shown")
        text = " ".join(mon.text().split())
        for word in name.split():
            assert word in text, word
        assert "[SV#1234567890A]" in text.replace(" ", "") or "[SV#1234567890A]" in text
        assert all(len(line) <= 80 for line in mon.text().splitlines())
