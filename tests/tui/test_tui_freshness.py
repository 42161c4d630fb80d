"""Issue 10 item 2: every panel knows its own age. A panel whose own read fails is dimmed and says
why in its header, whatever the other panels do; the status bar's age is the oldest visible part's.
The simulator drops one command (reliability/freshness.py: drop_commands) while the rest answers."""

from __future__ import annotations

import re

from tui_helpers import monitor

from reliability.freshness import drop_commands, header


async def test_a_variables_page_whose_read_fails_is_dimmed_and_says_why(tmp_path):
    async with monitor(tmp_path) as mon:
        mon.sim.state.set_variable("B", 3, 42)
        await mon.show("variables")
        panel = mon.app.panel("variables")
        await mon.until(lambda: len(panel.values) == panel.page and panel.values[3] == 42)
        assert header(mon, "variables") == "" and not panel.has_class("-stale-part")
        with drop_commands(mon.sim, {0x302}) as dropped:  # the plural B read, nothing else
            # The STALE line takes the blank line under the bar: the page keeps its size (trust2).
            await mon.until(lambda: re.search(r"no answer to the B000-B0\d\d read", header(mon, "variables")))
            assert header(mon, "variables").startswith("STALE")
            assert panel.has_class("-stale-part")
            assert "42" in mon.text()  # the old values stay, dimmed and marked, not blanked
            # The status still answers (not OFFLINE; the unanswered reads make it TIMING OUT), yet
            # the bar's age is the page's, and once that is past a few rounds the bar says STALE.
            await mon.until(lambda: "data 1." in mon.bar())
            await mon.until(lambda: "STALE" in mon.bar())
            assert "OFFLINE" not in mon.bar() and ("data 2." in mon.bar() or "data 3." in mon.bar())
            assert mon.app.session.reading("status").ok
            assert dropped["dropped"] >= 2
        await mon.until(lambda: header(mon, "variables") == "" and not panel.has_class("-stale-part"))
        await mon.until(lambda: "STALE" not in mon.bar())


async def test_the_dashboard_dims_only_the_part_whose_read_fails(tmp_path):
    async with monitor(tmp_path) as mon:
        dash = mon.app.panel("dashboard")
        axes, job = dash.query_one("#axes"), dash.query_one("#job")
        await mon.until(lambda: "LINE" in mon.text() and header(mon, "dashboard") == "")
        with drop_commands(mon.sim, {0x77}):  # torque only
            await mon.until(lambda: "Torque" in header(mon, "dashboard"))
            words = header(mon, "dashboard")
            assert "no answer to the R1 torque read" in words, words
            assert "Job" not in words and "Positions" not in words, words
            assert axes.has_class("-stale-part") and not job.has_class("-stale-part")
            # The job part keeps being read and stays fresh.
            before = mon.app.session.reading("job").at
            await mon.until(lambda: mon.app.session.reading("job").at > before)
            assert not job.has_class("-stale-part")
        await mon.until(lambda: header(mon, "dashboard") == "" and not axes.has_class("-stale-part"))
