"""The number beside a trend is the latest read, or visibly marked (trust).

A trend keeps a sample at most every 2 s (trend_series.SPACING); the number at a sparkline's right
was that sample, up to 2 s older than the table beside it (paused in the demo: the table said
torque S 4, the trend -18 %). Here the session's clock is a FixedClock that the test moves, so a
read between two samples is made deterministically: no sleep, no race with the 2 s.
"""

from __future__ import annotations

import contextlib
from typing import Iterator

from hses_tui.protocol import VarType
from hses_tui.sim import RunningSimulator, SimConfig
from hses_tui.sim.refusal import Refusal
from hses_tui.tui.clock import FixedClock
from hses_tui.tui.screens.trends import TrendView
from hses_tui.tui.widgets.trends import TrendPanel
from tui_helpers import monitor

from reliability.freshness import drop_commands, header

TORQUE = 0x77  # PROTOCOL.md §5.8


@contextlib.contextmanager
def refuse_commands(sim: RunningSimulator, commands: set[int], code: int = 0xA001) -> Iterator[None]:
    """While inside, the controller answers the robot-port ``commands`` with an error (0x1F + code),
    as a controller does for a read it will not give; everything else is answered."""
    inner = sim.sim
    execute = inner._execute

    def refusing(req):
        if req.command in commands:
            raise Refusal(code)
        return execute(req)

    inner._execute = refusing
    try:
        yield
    finally:
        del inner._execute


def trend_row(mon, key: str):
    return mon.app.panel("dashboard").query_one(TrendPanel).rows().get(key)


def row_text(mon, key: str) -> str:
    """The trend row of ``key`` as on screen (its own cells only: a column may be beside it)."""
    row = trend_row(mon, key)
    if row is None or not row.region.height:
        return ""
    lines = mon.text().splitlines()
    region = row.region
    bottom = region.bottom - 1  # the value sits at the bottom of a row two or three lines high
    return lines[bottom][region.x:region.right].strip() if bottom < len(lines) else ""


def trend_number(mon, key: str) -> str:
    """What the row shows right of its sparkline: ``40 %``, ``- refused``."""
    text = row_text(mon, key)
    return text.rstrip(" ")[-9:].strip().lstrip("▁▂▃▄▅▆▇█").strip() if text else ""


def table_torque(mon, axis: str) -> str:
    """The axes table's Torque % for ``axis`` as on screen (right-aligned under its header)."""
    lines = mon.text().splitlines()
    head = next((line for line in lines if "Torque %" in line), "")
    if not head:
        return ""
    end = head.index("Torque %") + len("Torque %")
    for line in lines[lines.index(head) + 1:]:
        if line.split()[:1] == [axis]:
            return line[end - 11:end].strip()
    return ""


def torque_40(sim: RunningSimulator) -> None:
    """Before the app starts: with a FixedClock every read until the test moves it is one sample."""
    sim.state.group("R1").torque[0] = 40


async def _torque_trend(mon, value: int) -> None:
    mon.sim.state.group("R1").torque[0] = value
    await mon.until(lambda: trend_number(mon, "torque 0") == f"{value} %", message="no torque trend row")


async def test_the_number_beside_a_trend_is_the_latest_read_not_the_last_sample(tmp_path):
    clock = FixedClock()
    async with monitor(tmp_path, size=(100, 32), clock=clock, prepare=torque_40) as mon:
        await _torque_trend(mon, 40)
        series = mon.app.panel("dashboard").trends.get("torque 0")
        samples = len(series.samples)
        mon.sim.state.group("R1").torque[0] = -18
        clock.advance(0.5)  # the next reads come 0.5 s after the sample: none of them is a sample
        await mon.until(lambda: table_torque(mon, "S") == "-18", message=mon.text())
        await mon.until(lambda: trend_number(mon, "torque 0") == "-18 %", timeout=8,
                        message=f"the table says -18, the trend row: {row_text(mon, 'torque 0')!r}")
        assert len(series.samples) == samples  # the sparkline keeps its 2-s samples
        assert not trend_row(mon, "torque 0").has_class("-stale-part")


async def test_a_refused_torque_read_shows_no_old_number_beside_the_trend(tmp_path):
    async with monitor(tmp_path, size=(100, 32)) as mon:
        await _torque_trend(mon, 40)
        with refuse_commands(mon.sim, {TORQUE}):
            await mon.until(lambda: "Not available: torque" in mon.text() and table_torque(mon, "S") == "-",
                            message=mon.text())
            await mon.until(lambda: trend_number(mon, "torque 0") == "- refused", timeout=8,
                            message=f"the table says -, the trend row: {row_text(mon, 'torque 0')!r}")
            assert "40 %" not in row_text(mon, "torque 0")
            assert trend_row(mon, "torque 0").has_class("-stale-part")
        await mon.until(lambda: trend_number(mon, "torque 0") == "40 %")
        await mon.until(lambda: not trend_row(mon, "torque 0").has_class("-stale-part"))


async def test_a_refused_watched_variable_shows_no_old_number_beside_its_trend(tmp_path):
    async with monitor(tmp_path, size=(120, 40), watch=("D010",)) as mon:  # trends beside the watch list
        mon.sim.state.d[10] = 77
        await mon.until(lambda: trend_number(mon, "watch D010") == "77", message=mon.text())
        with refuse_commands(mon.sim, {VarType.D.value.single}):
            await mon.until(lambda: trend_number(mon, "watch D010") == "- refused", timeout=8,
                            message=f"the trend row: {row_text(mon, 'watch D010')!r}")
            assert trend_row(mon, "watch D010").has_class("-stale-part")
        await mon.until(lambda: trend_number(mon, "watch D010") == "77")


async def test_a_dropped_torque_read_keeps_the_last_number_dimmed_and_says_why(tmp_path):
    """A lost read is the panels' case: the last good number stays, dimmed, the header says why."""
    async with monitor(tmp_path, size=(100, 32)) as mon:
        await _torque_trend(mon, 40)
        with drop_commands(mon.sim, {TORQUE}):
            await mon.until(lambda: "no answer to the R1 torque read" in header(mon, "dashboard"))
            await mon.until(lambda: trend_row(mon, "torque 0").has_class("-stale-part"))
            assert trend_number(mon, "torque 0") == "40 %"
        await mon.until(lambda: not trend_row(mon, "torque 0").has_class("-stale-part"))


async def test_another_group_is_never_drawn_under_the_first_groups_axis_names(tmp_path):
    async with monitor(tmp_path, size=(100, 32), config=SimConfig(motion=False, base_axes=2)) as mon:
        mon.sim.state.group("B1").torque[0] = -7
        await _torque_trend(mon, 40)
        await mon.press("g")
        await mon.until(lambda: "Group B1" in mon.text() and table_torque(mon, "1") == "-7", message=mon.text())
        await mon.until(lambda: trend_number(mon, "torque 0") == "-7 %", timeout=8, message=mon.text())
        assert row_text(mon, "torque 0").startswith("torque 1"), row_text(mon, "torque 0")
        assert not any(line.strip().startswith("torque S") for line in mon.text().splitlines()), mon.text()


async def _trend_view_of(mon, key: str) -> TrendView:
    await mon.press("v")
    view = await mon.until(lambda: isinstance(mon.app.screen, TrendView) and mon.app.screen)
    keys = view.keys
    for _ in range(keys.index(key)):
        await mon.press("down")
    await mon.until(lambda: view.key == key)
    return view


def range_line(mon) -> str:
    return "\n".join(line for line in mon.text().splitlines() if "latest" in line or "STALE" in line)


async def test_the_trends_view_says_the_latest_read_and_the_max_of_every_read(tmp_path):
    clock = FixedClock()
    async with monitor(tmp_path, size=(100, 32), clock=clock, prepare=torque_40) as mon:
        await _torque_trend(mon, 40)
        clock.advance(0.5)  # reads between two samples from here on
        mon.sim.state.group("R1").torque[0] = 90
        await mon.until(lambda: table_torque(mon, "S") == "90")
        mon.sim.state.group("R1").torque[0] = -18
        await mon.until(lambda: table_torque(mon, "S") == "-18")
        await _trend_view_of(mon, "torque 0")
        await mon.until(lambda: "latest -18 %" in range_line(mon), timeout=8, message=range_line(mon))
        assert "max 90 %" in range_line(mon) and "min -18 %" in range_line(mon), range_line(mon)


async def test_the_trends_view_marks_a_latest_value_whose_read_fails(tmp_path):
    clock = FixedClock()  # the age does not grow: only the failed read can mark it
    async with monitor(tmp_path, size=(100, 32), clock=clock, prepare=torque_40) as mon:
        await _torque_trend(mon, 40)
        view = await _trend_view_of(mon, "torque 0")
        await mon.until(lambda: "latest 40 %" in range_line(mon))
        with drop_commands(mon.sim, {TORQUE}):
            await mon.until(lambda: "no answer to the R1 torque read" in range_line(mon), timeout=8,
                            message=range_line(mon))
            assert "latest 40 % (STALE" in range_line(mon), range_line(mon)
            assert view.query_one("#trend-range").has_class("-stale-part")
        await mon.until(lambda: "STALE" not in range_line(mon) and "latest 40 %" in range_line(mon))
