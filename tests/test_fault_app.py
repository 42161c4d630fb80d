"""Concurrency and terminal faults with the real app (pilot, and a real subprocess under a pty),
plus the app under heavy loss. 127.0.0.1 only; waits are conditions with deadlines.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import network, terminal  # noqa: E402
from reliability.common import Scale, app_on, simulator, wait_until  # noqa: E402
from hses_tui.sim import Faults, SimConfig  # noqa: E402

SCALE = Scale.quick()


async def test_a_concurrent_change_is_noticed_on_confirm_and_nothing_is_written(tmp_path):
    row = await terminal.concurrent_edit(tmp_path, SCALE)
    assert row.figures["B005"] == 99
    assert row.figures["writes after control"] == [("B005", 99), ("B006", 66)]
    assert row.ok is True, row.result


async def test_resize_storm_and_extreme_sizes_keep_the_status_bar(tmp_path):
    row = await terminal.resize_storm(tmp_path, SCALE)
    assert row.figures["problems"] == []
    assert row.ok is True, row.result


@pytest.mark.skipif(sys.platform != "linux", reason="pty + SIGHUP test is for Linux")
async def test_sighup_during_a_download_exits_and_leaves_no_file(tmp_path):
    row = await terminal.sighup_during_download(tmp_path, SCALE)
    assert row.figures["in transfer when hung up"]
    assert row.figures["exit"] is not None and row.figures["files left"] == []
    assert not row.figures["traceback on screen"]


async def test_app_goes_offline_stale_and_recovers_after_silence(tmp_path):
    async with simulator(SimConfig(motion=False), Faults(loss=0.1, seed=7)) as sim:
        out = await network.app_outage(sim, tmp_path, Scale(app_seconds=0.5))
    # app_outage waits (with deadlines) for OFFLINE, then STALE, then ONLINE without STALE.
    assert out["app ok"], out
    assert {"t_first_status", "t_offline", "t_stale", "t_recover"} <= out.keys()


async def test_app_shows_the_status_under_50_percent_loss(tmp_path):
    """Regression (found by the matrix, fixed in the poller by fad3629): the status was posted only
    after detect() had succeeded once, and detect needs ~8 reads in a row, so under heavy loss the
    app never showed the status it did read."""
    async with simulator(SimConfig(motion=False), Faults(loss=0.5, seed=11)) as sim:
        async with app_on(sim, tmp_path, wait_status=False) as run:
            await run.until(lambda: "TEACH" in run.bar(), 6.0, "the status was never shown")


async def test_log_lines_are_bounded_while_the_log_screen_is_hidden(tmp_path):
    """Regression (found by scripts/soak.py): while the Log tab had never been shown, its RichLog
    had no size and queued every write in an unbounded deque (max_lines does not apply to
    deferred renders): a monitor left on one screen for days grew without bound."""
    from textual.widgets import RichLog

    from hses_tui.tui.screens.log import MAX_LINES

    async with simulator(SimConfig(motion=False)) as sim:
        async with app_on(sim, tmp_path) as run:
            # Built (a screen is built when first needed: hses_tui/tui/panes.py), never shown.
            log = (await run.app.ready_panel("log")).query_one("#events", RichLog)
            for n in range(MAX_LINES + 500):
                run.app.log_event("link", f"event {n}")
            await run.pilot.pause()
            assert len(run.app.events) <= MAX_LINES
            assert len(log.lines) + len(log._deferred_renders) <= MAX_LINES
            # Opening the Log screen shows the most recent entries, the newest last.
            await run.show("log")
            last = f"event {MAX_LINES + 499}"
            await run.until(lambda: last in run.text(), 10.0, "the newest entry is not shown")
            assert len(log.lines) + len(log._deferred_renders) <= MAX_LINES


async def test_a_slow_poll_interval_paints_new_data_without_crashing(tmp_path):
    """At 1 s per round every screen update arrives long after the previous paint. Textual 8.2.8's
    ``set_timer(0.0, ...)`` raises ZeroDivisionError in Timer._run (``(now - start) / interval``),
    so a paint scheduled with a zero delay would take the app down (seen in a work-in-progress
    app.py during the fault matrix)."""
    async with simulator(SimConfig(motion=False)) as sim:
        async with app_on(sim, tmp_path, interval=1.0) as run:
            await run.show("variables")
            sim.state.b[3] = 201
            await run.until(lambda: "201" in run.text(), 10.0, "B003 never painted")
            sim.state.b[3] = 202
            await run.until(lambda: "202" in run.text(), 10.0, "the second value never painted")
            assert run.app.is_running


async def test_switching_screens_does_not_accumulate_widgets(tmp_path):
    """Found by scripts/soak.py: Textual's Footer left ~20 detached key widgets alive per screen switch
    (a data-binding watcher on the Footer held them); the app's KeysBar has none. No widget may pile up."""
    import gc

    from textual.widget import Widget

    def detached_widgets() -> int:
        gc.collect()
        return sum(1 for w in gc.get_objects() if isinstance(w, Widget) and not w.is_attached)

    async with simulator(SimConfig(motion=False)) as sim:
        async with app_on(sim, tmp_path, record=False) as run:
            for n in range(1, 15):  # every screen visited twice: everything lazy is built
                await run.press(str(n % 7 + 1))
            before = detached_widgets()
            for n in range(1, 15):  # each screen twice more: the Footer's leak was ~20 a switch
                await run.press(str(n % 7 + 1))
            after = detached_widgets()
            assert after - before <= 5, f"{after - before} more detached widgets after 14 more screen switches"


async def test_one_dropped_read_dims_its_panel_and_says_why(tmp_path):
    from reliability import freshness

    row = await freshness.one_read_dropped(tmp_path, SCALE)
    assert row.figures["says why"] and row.figures["dimmed"] and row.figures["bar says STALE"], (
        row.figures["header"], row.figures["page"], row.figures)
    assert row.ok is True, row.result


async def test_a_dropped_status_read_shows_timing_out_before_offline(tmp_path):
    from reliability import freshness

    row = await freshness.status_read_dropped(tmp_path, SCALE)
    assert row.figures["during"][:2] == ["TIMING OUT", "OFFLINE"] and row.figures["after"][0] == "TIMING OUT"
    assert row.ok is True, row.result
