"""What a screen says about its own data is true (trust2): the age of a part read less often
than every round, the I/O page label while its reads fail, the Variables page size while the
freshness header shows and hides.
"""

from __future__ import annotations

from hses_tui.tui.clock import FixedClock
from tui_helpers import monitor

from reliability.freshness import header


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
