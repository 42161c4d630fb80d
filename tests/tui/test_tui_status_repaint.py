"""The status bar's steady cost (issue 11 §5, bench 5): the round trip is taken at most once a
second, and a change repaints only the line it is on (each repaint is bytes over SSH)."""

from __future__ import annotations

from textual.app import App, ComposeResult
from textual.geometry import Region

from hses_tui.protocol import Status
from hses_tui.tui.widgets.status_bar import StatusBar
from tui_helpers import screen_text


class BarApp(App):
    def compose(self) -> ComposeResult:
        yield StatusBar(id="bar")


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


async def test_the_round_trip_shown_changes_at_most_once_a_second_and_is_the_last_attempts():
    app = BarApp()
    async with app.run_test(size=(100, 4)) as pilot:
        bar = app.query_one(StatusBar)
        bar.clock = clock = Clock()
        bar.change(name="cell3", link="ONLINE", rtt_ms=1, age_s=0.2, stale=False)
        await pilot.pause()
        assert "ONLINE  1ms" in screen_text(app)
        for rtt, age in ((2, 0.3), (0, 0.4), (2, 0.5)):  # 10 Hz: 0 / 1 / 2 ms from read to read
            clock.now += 0.1
            bar.change(rtt_ms=rtt, age_s=age)
            await pilot.pause()
            assert "ONLINE  1ms" in screen_text(app)  # kept: under a second since it was taken
        clock.now += 1.0
        bar.change(age_s=0.6)  # the next update a second later takes the last attempt's figure
        await pilot.pause()
        assert "ONLINE  2ms" in screen_text(app)
        bar.change(link="TIMING OUT", rtt_ms=None)
        await pilot.pause()
        assert "ms" not in screen_text(app).splitlines()[0]


async def test_a_change_repaints_only_the_line_it_is_on():
    app = BarApp()
    async with app.run_test(size=(100, 4)) as pilot:
        bar = app.query_one(StatusBar)
        bar.change(name="cell3", link="ONLINE", rtt_ms=1, age_s=0.2, stale=False, status=Status.from_flags(play=True, servo_on=True),
                   job_line="L1 MOVJ VJ=50")
        await pilot.pause()
        refreshed: list[tuple[Region, ...]] = []
        real = bar.refresh
        bar.refresh = lambda *regions, **kw: (refreshed.append(regions), real(*regions, **kw))[1]
        bar.change(job_line="L2 MOVL V=500")  # the second line only
        await pilot.pause()
        assert refreshed == [(Region(0, 1, bar.size.width, 1),)]
        assert "L2 MOVL V=500" in screen_text(app).splitlines()[1]
        refreshed.clear()
        bar.change(age_s=0.4)  # the same words ("data <1s old"): nothing to repaint
        bar.change(rtt_ms=1.2)  # "1ms" still
        await pilot.pause()
        assert refreshed == []
        bar.change(stale=True, age_s=12.0)  # the first line only
        await pilot.pause()
        assert refreshed == [(Region(0, 0, bar.size.width, 1),)]
        assert "STALE" in screen_text(app).splitlines()[0]
