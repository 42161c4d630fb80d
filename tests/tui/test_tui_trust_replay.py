"""A replay moved back in time (trust): the trends show the recording up to the cursor, not what
came after it. A trend's number and samples went only forward: after a jump back the number beside
D010's trend still said the later 1 while the watch list said the first round's value."""

from __future__ import annotations

from test_record import record_a_job_with_an_alarm
from test_tui_replay import Replay, settings

from hses_tui.record import Recording
from hses_tui.tui.replay import ReplayApp
from hses_tui.tui.screen_text import screen_text
from hses_tui.tui.widgets.trends import TrendPanel


def trend_number(app: ReplayApp, key: str) -> str:
    row = app.panel("dashboard").query_one(TrendPanel).rows().get(key)
    if row is None or not row.region.height:
        return ""
    lines = screen_text(app).splitlines()
    region = row.region
    return lines[region.bottom - 1][region.right - 10:region.right].strip()


async def test_a_replay_moved_back_shows_the_trends_up_to_the_cursor(tmp_path) -> None:
    path = tmp_path / "cell3.hsesrec"
    await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(140, 40)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY"))
        app.move_to(len(app.recording) - 1)  # the end: D010 counted 1
        await r.until(lambda: trend_number(app, "watch D010") == "1", "no D010 trend of 1 at the end")
        first = app.recording.state_at(0)["values"]["D010"]
        assert first != 1
        app.move_to(0)  # the start: D010 as the first round recorded it
        await r.until(lambda: trend_number(app, "watch D010") == str(first),
                      f"back at the start (D010 {first}), the trend says {trend_number(app, 'watch D010')!r}")
        series = app.panel("dashboard").trends.get("watch D010")
        assert all(t <= app.replay_clock.t for t, _ in series.samples)  # nothing after the cursor
