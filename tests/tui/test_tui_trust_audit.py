"""Derived and kept values beyond the trends (trust audit): each is the latest read, or marked.

- The System screen reads its slow data every 5 s and says "nothing new" (None) between: that
  cleared a failed read's STALE at the next round, so the hour meters of a read that got no
  answer were shown as fresh (hses_tui/session/session.py, PanelRead).
- "N retries in the last minute" was counted at each status read only: paused, it kept saying
  so for as long as the pause lasted (session.retries_last_minute).
"""

from __future__ import annotations

import re

from hses_tui.sim import Faults
from hses_tui.tui.clock import FixedClock
from tui_helpers import monitor

from reliability.freshness import drop_commands, header

HOUR_METER = 0x88  # PROTOCOL.md §5.20


async def test_a_system_read_without_answer_stays_stale_until_a_read_answers(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("system")
        await mon.until(lambda: "control power on" in mon.text() and header(mon, "system") == "")
        with drop_commands(mon.sim, {HOUR_METER}) as dropped:
            await mon.until(lambda: "no answer" in header(mon, "system"), timeout=20)
            # Before, the next round's "nothing new" made it fresh again within 0.25 s: it never aged.
            await mon.until(lambda: re.search(r"STALE [3-9] s", header(mon, "system")), timeout=10,
                            message=f"the System header: {header(mon, 'system')!r}")
            assert mon.app.panel("system").has_class("-stale-part")
            # The bar goes by the part's own threshold: its 5 s cadence plus the rounds any part
            # may miss (session.stale_after_for), not at 2 s as an every-round part.
            await mon.until(lambda: "STALE" in mon.bar(), timeout=15, message=f"the bar: {mon.bar()!r}")
            assert dropped["dropped"] >= 1
        await mon.until(lambda: header(mon, "system") == "", timeout=20)


async def test_paused_for_a_minute_the_bar_counts_no_retries_in_the_last_minute(tmp_path):
    clock = FixedClock()
    async with monitor(tmp_path, clock=clock, faults=Faults(answer_loss=0.3, seed=3)) as mon:
        await mon.until(lambda: re.search(r"retr(y|ies)", mon.bar()), timeout=20, message="no retry counted")
        mon.sim.faults = Faults()
        await mon.press("space")
        await mon.until(lambda: "PAUSED" in mon.bar())
        clock.advance(61.0)  # a minute later, with no read since
        await mon.until(lambda: not re.search(r"retr(y|ies)", mon.bar()), timeout=8,
                        message=f"the bar: {mon.bar()!r}")


async def test_an_alarm_still_on_the_banner_after_its_clearing_read_failed_is_dimmed(tmp_path):
    """The alarm bits go off, the read that would clear the list gets no answer: the banner still
    lists the alarm (the last good read). It was dimmed only while a bit said ALARM, so it stood
    there as active, undimmed, with nothing in the header."""
    async with monitor(tmp_path) as mon:
        mon.sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2)
        banner = mon.app.panel("dashboard").query_one("#alarm-banner")
        await mon.until(lambda: "4107" in mon.text() and header(mon, "dashboard") == "")
        with drop_commands(mon.sim, {0x70, 0x30A}):  # the active alarm reads (PROTOCOL.md §5.1)
            mon.sim.state.clear_alarms()
            await mon.until(lambda: not mon.app.session.status.alarm)
            await mon.until(lambda: "Active alarms" in header(mon, "dashboard"), timeout=10,
                            message=f"the header: {header(mon, 'dashboard')!r}")
            assert "4107" in mon.text() and banner.has_class("-stale-part")
        await mon.until(lambda: "4107" not in mon.text() and header(mon, "dashboard") == "")


async def test_a_refused_job_read_leaves_no_old_instruction_as_current(tmp_path):
    """The job read refused (a good answer, no job): the Dashboard says "JOB not available"; the
    status line kept the last line's instruction ("L2 CALL JOB:WELD-A01") as if it ran now."""
    from test_tui_trust_trends import refuse_commands

    async with monitor(tmp_path, size=(80, 24)) as mon:
        mon.sim.state.job.line = 2
        listing = mon.app.panel("dashboard").query_one("#job-listing")
        await mon.until(lambda: "L2 CALL JOB:WELD-A01" in mon.text().splitlines()[1])
        with refuse_commands(mon.sim, {0x73}):  # the executing job's information (PROTOCOL.md §5.4)
            await mon.until(lambda: "JOB   not available" in mon.text())
            await mon.until(lambda: "L2 CALL" not in mon.text().splitlines()[1], timeout=8,
                            message=f"the status line: {mon.text().splitlines()[1]!r}")
            assert listing.has_class("-stale-part")  # the listing's marked line is not current either
        await mon.until(lambda: "L2 CALL JOB:WELD-A01" in mon.text().splitlines()[1])


async def test_the_fleet_says_an_alarm_list_is_stale_not_that_it_was_never_read(tmp_path):
    from test_tui_fleet import fleet_monitor, row

    from hses_tui.sim import SimConfig

    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2) as (mon, sims):
        sims[1].sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2)
        await mon.until(lambda: "4107 OUT OF RANGE" in row(mon, "cell-2"))
        with drop_commands(sims[1], {0x70, 0x30A}):  # its active alarm reads (PROTOCOL.md §5.1)
            await mon.until(lambda: "4107" not in row(mon, "cell-2"), timeout=10)
            assert "ALARM (list STALE)" in row(mon, "cell-2"), row(mon, "cell-2")
        await mon.until(lambda: "4107 OUT OF RANGE" in row(mon, "cell-2"))
