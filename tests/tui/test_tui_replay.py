"""``hses-tui --replay``: a recording of the simulator (a job, an alarm raised and reset) opened
in the real app under pilot: jump to the alarm, step back, read what the screen shows."""

from __future__ import annotations

from pathlib import Path

from sim_helpers import wait_until
from test_record import T0, record_a_job_with_an_alarm

from hses_tui.config import Settings
from hses_tui.record import Recording
from hses_tui.record.export import clock_text
from hses_tui.tui.replay import ReplayApp
from hses_tui.tui.screen_text import screen_text


class Replay:
    def __init__(self, app: ReplayApp, pilot) -> None:
        self.app, self.pilot = app, pilot

    def text(self) -> str:
        return screen_text(self.app)

    async def until(self, predicate, message: str = "") -> None:
        async def check():
            await self.pilot.pause()
            return predicate()

        try:
            await wait_until(check, 15.0, message)
        except AssertionError as exc:
            raise AssertionError(f"{exc}; the screen shows:\n{self.text()}") from None

    async def press(self, *keys: str) -> None:
        await self.pilot.press(*keys)
        await self.pilot.pause()

    def shows(self, *parts: str) -> bool:
        text = self.text()
        return all(part in text for part in parts)


def settings(tmp_path: Path) -> Settings:
    return Settings(log_dir=tmp_path / "log", download_dir=tmp_path)


async def test_replay_jumps_to_the_alarm_and_steps_back(tmp_path) -> None:
    path = tmp_path / "cell3.hsesrec"
    marks = await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY", "JOB   WELD", "LINE  1 ", "■ RUNNING", "□ ALARM"),
                      "the first round is not shown")
        assert f"REPLAY {clock_text(T0).replace('T', ' ')}" in r.text().splitlines()[0]
        await r.press("A")  # the next alarm
        alarm_at = clock_text(T0 + 0.1 * marks["alarm"]).replace("T", " ")
        await r.until(lambda: r.shows(f"REPLAY {alarm_at}", "LINE  5 ", "□ RUNNING", "■ ALARM"),
                      "the alarm round is not shown")
        assert "ALARM" in r.text().splitlines()[1] and "STOPPED" in r.text().splitlines()[1]
        await r.press("comma")  # a round back: the job still running at line 4, no alarm
        await r.until(lambda: r.shows("LINE  4 ", "■ RUNNING", "□ ALARM"), "the round before is not shown")
        # Forward round by round past the alarm (a round-trip change can be a round of its own).
        reset = app.recording.index_at(T0 + 0.1 * marks["reset"])
        while app.index < reset:
            await r.press("full_stop")
        await r.until(lambda: r.shows("LINE  5 ", "■ RUNNING", "□ ALARM"), "the reset is not shown")
        await r.press("comma", "2")  # the Alarms screen at the alarm round: the recorded alarm
        await r.until(lambda: app.active_id == "alarms" and r.shows("4107", "OUT OF RANGE"),
                      "the Alarms screen lacks the alarm")


async def test_replay_jumps_to_a_time_and_to_the_next_change_and_sends_nothing(tmp_path) -> None:
    path = tmp_path / "cell3.hsesrec"
    marks = await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY", "LINE  1 "))
        await r.press("T")
        await r.pilot.press(*clock_text(T0 + 0.1 * marks["d010"])[11:23], "enter")
        await r.until(lambda: app.index == app.recording.index_at(T0 + 0.1 * marks["d010"]) and r.shows("LINE  7 "),
                      "the jump to a time did not land")
        while app.cursor >= T0 + 0.1 * marks["d010"]:
            await r.press("comma")
        await r.press("N")  # the next change of a value: D010 (the prompt offers "line" first)
        await r.pilot.press("backspace", "backspace", "backspace", "backspace", *"D010", "enter")
        await r.until(lambda: abs(app.cursor - (T0 + 0.1 * marks["d010"])) < 1e-6,
                      "the next change of D010 was not found")
        # Writes and control are refused here, not sent: there is no client at all.
        await r.press("o")  # Dashboard: servo on/off
        await r.until(lambda: any("refused" in str(n.message) for n in app._notifications),
                      "servo was not refused")
        assert app.client is None and app.session.client is None
        assert "READ-ONLY" in r.text().splitlines()[0]
        await r.press("L")  # the timeline: the alarm raised, chosen with Enter
        await r.until(lambda: r.shows("Timeline:", "raised 4107 OUT OF RANGE", "RUNNING off"))
        raised = next(i for i, e in enumerate(app.moments) if e.text.startswith("raised"))
        await r.press("home", *["down"] * raised, "enter")
        await r.until(lambda: app.index == app.moments[raised].index and r.shows("■ ALARM"),
                      "the timeline did not jump to the alarm")


async def test_the_app_records_its_own_rounds_with_record(tmp_path) -> None:
    from tui_helpers import monitor

    path = tmp_path / "live.hsesrec"

    def running(sim) -> None:
        sim.state.set_mode("PLAY", remote=True)
        sim.state.set_servo(True)
        sim.state.tasks[0].job, sim.state.tasks[0].line = b"WELD", 3
        sim.state.running = True

    async with monitor(tmp_path, prepare=running, record=str(path), watch=("D010",)) as mon:
        def recorded(predicate) -> bool:
            try:
                return any(predicate(state) for _, state in Recording.open(path).states())
            except Exception:
                return False

        from hses_tui.record.export import cell

        await mon.until(lambda: recorded(lambda s: cell(s, "line") == 3 and cell(s, "running") == 1),
                        message="the first rounds never reached the file")
        mon.sim.state.raise_alarm(4107, "OUT OF RANGE")
        mon.sim.state.d[10] = 99
        await mon.until(lambda: recorded(lambda s: cell(s, "alarms") == "4107 OUT OF RANGE"
                                         and cell(s, "D010") == 99),
                        message="the alarm never reached the file")
        assert any("recording every round into" in e.text for e in mon.app.events)
    rec = Recording.open(path)
    assert rec.end is not None and rec.note == ""  # closed with the app
    assert rec.header["watch"] == [{"address": "D010"}]


async def test_replay_plays_at_100x_to_the_end_and_stops(tmp_path) -> None:
    path = tmp_path / "cell3.hsesrec"
    await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(140, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY PAUSED 1x"))
        await r.press("plus", "plus", "plus", "plus", "plus", "plus", "plus")
        await r.until(lambda: r.shows("REPLAY PAUSED 100x"), "the speed did not reach 100x")
        await r.press("minus")
        await r.until(lambda: app.speed == 50)
        await r.press("plus", "space")
        await r.until(lambda: app.index == len(app.recording) - 1 and not app.playing,
                      "playback did not run to the end and stop")
        await r.until(lambda: r.shows("REPLAY PAUSED 100x", f"round {len(app.recording)}/"))


async def test_a_round_recorded_without_an_answer_replays_as_stale(tmp_path) -> None:
    from hses_tui.client import ClientConfig, HSESClient
    from hses_tui.record import Recorder, RecordingWriter, RoundReader
    from hses_tui.sim import Faults, SimConfig
    from sim_helpers import running_sim

    path = tmp_path / "gap.hsesrec"
    faults = Faults()
    async with running_sim(SimConfig(motion=False), faults=faults) as sim:
        sim.state.tasks[0].job, sim.state.tasks[0].line = b"WELD", 12
        host, port = sim.robot_address
        async with HSESClient(ClientConfig(host, port, sim.file_address[1], timeout=0.05, retries=0)) as client:
            reader = RoundReader(client)
            recorder = Recorder(RecordingWriter(path, {"controller": "cell3"}), 60.0)
            recorder.add(T0, await reader.read())
            faults.robot_port_silent = True
            for n in (1, 2, 3, 4, 5, 6):  # the controller silent for 5 s of recorded time
                recorder.add(T0 + n, await reader.read())
            recorder.close()
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("LINE  12 ") and "STALE" not in r.text())
        await r.press("full_stop")  # into the gap: the last good values, dimmed, with their age
        await r.until(lambda: r.shows("STALE 1 s: no answer (recorded)", "LINE  12 "),
                      "a lost round was not shown as stale")
        assert "OFFLINE" in r.text().splitlines()[0] or "TIMING OUT" in r.text().splitlines()[0]


async def test_a_damaged_or_hostile_recording_replays_without_a_crash_or_raw_controls(tmp_path) -> None:
    import gzip
    import json

    path = tmp_path / "odd.hsesrec"
    lines = [{"format": "hses-tui recording", "controller": "cell\x1b[2J3", "interval": "fast",
              "encoding": "no-such-codec", "group": 7},
             {"t": T0, "snap": 1, "status": [0x4c, 0x50], "alarms": [{"code": 4107, "name": "BAD\x1b]0;x\x07"}],
              "job": {"name": "W\x1bLD", "line": 3, "step": 1, "speed": 10000}, "link": "ONLINE"},
             {"t": T0 + 1, "status": "running", "job": {"name": 5}},
             {"t": T0 + 2, "pulse": [99] * 13, "torque": [1, 2]}]
    path.write_bytes(gzip.compress(("\n".join(json.dumps(x) for x in lines) + "\n").encode()))
    rec = Recording.open(path)
    assert "not valid" in rec.note and rec.header["interval"] == 0.5 and rec.header["encoding"] == "cp932"
    app = ReplayApp(settings(tmp_path), rec)
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY", "LINE  3 ", "■ ALARM"))
        assert "\x1b" not in r.text() and "cell␛[2J3" in r.text()
        await r.press("2")
        await r.until(lambda: r.shows("4107", "BAD␛]0;x␇"), "the alarm name is not shown visibly")
        await r.press("1", "full_stop", "full_stop")  # the invalid status: not known, shown stale
        await r.until(lambda: app.index == 2 and r.shows("STALE", "no answer (recorded)"))
        assert "\x1b" not in r.text()


async def test_a_time_where_nothing_was_recorded_replays_as_stale(tmp_path) -> None:
    from hses_tui.record import Recorder, RecordingWriter

    path = tmp_path / "silence.hsesrec"
    recorder = Recorder(RecordingWriter(path, {"interval": 0.5, "snapshot_s": 10.0}), 10.0)
    fields = {"status": [0x48, 0x40], "job": {"name": "J", "line": 8, "step": 0, "speed": 100},
              "link": "ONLINE"}
    for t in (T0, T0 + 10, T0 + 80):
        recorder.add(t, fields)
    recorder.close()
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("LINE  8 ") and "STALE" not in r.text().splitlines()[0])
        await r.press("T")
        await r.pilot.press(*"+15", "enter")  # 5 s after the last record: still known
        await r.until(lambda: abs(app.cursor - (T0 + 15)) < 1e-6)
        assert "STALE" not in r.text().splitlines()[0]
        await r.press("T")
        await r.pilot.press(*"+40", "enter")  # 30 s after it: the recorder was not running
        await r.until(lambda: "STALE" in r.text().splitlines()[0] and "OFFLINE" in r.text().splitlines()[0],
                      "a silence in the recording was shown as fresh")


async def test_a_recording_without_rounds_opens_and_says_so(tmp_path) -> None:
    import gzip

    path = tmp_path / "empty.hsesrec"
    path.write_bytes(gzip.compress(b'{"format": "hses-tui recording", "controller": "cell3"}\n'))
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("holds no rounds"))
        for key in ("space", "comma", "full_stop", "plus", "A"):
            await r.press(key)
        await r.press("T")
        await r.pilot.press(*"03:12", "enter")
        await r.until(lambda: r.shows("holds no rounds"))
        await r.press("escape", "N")
        await r.pilot.press("enter")
        await r.press("escape", "L")
        await r.until(lambda: r.shows("Timeline: 0 events"))


def focused_in(app: ReplayApp, screen: str) -> bool:
    widget, panel = app.focused, app.panel(screen)
    while widget is not None:
        if widget is panel:
            return True
        widget = widget.parent
    return False


async def test_every_screen_opens_in_a_replay_and_nothing_is_sent(tmp_path) -> None:
    path = tmp_path / "cell3.hsesrec"
    await record_a_job_with_an_alarm(path)
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(120, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY", "LINE  1 "))
        # Files last: leaving an empty Files screen for System bounces back to Files (the hidden
        # table's focus moves to a sibling in the hidden pane; an app/Textual focus matter,
        # reported, not changed here).
        for screen in ("dashboard", "alarms", "io", "variables", "system", "log", "files"):
            app.action_show(screen)  # what the number keys do
            await r.until(lambda: app.active_id == screen and focused_in(app, screen),
                          f"screen {screen} not shown")
            if screen == "log":
                await r.until(lambda: r.shows("raised 4107 OUT OF RANGE"), "the Log lacks the alarm")
            if screen != "files":  # (its pattern input takes letters)
                await r.press("A", "full_stop", "comma")  # the cursor keys work on the screens
        assert app.client is None and app.session.poller is None  # no connection was ever made


async def test_a_replay_shows_the_recorded_watch_list_on_the_dashboard(tmp_path) -> None:
    from tui_helpers import monitor

    path = tmp_path / "watched.hsesrec"

    def prepare(sim) -> None:
        sim.state.d[10] = 4711

    async with monitor(tmp_path, prepare=prepare, record=str(path), watch=("D010",)) as mon:
        from hses_tui.record.export import cell

        def recorded() -> bool:
            try:
                return any(cell(s, "D010") == 4711 for _, s in Recording.open(path).states())
            except Exception:
                return False

        await mon.until(recorded, message="D010 never reached the file")
    app = ReplayApp(settings(tmp_path), Recording.open(path))
    async with app.run_test(size=(140, 34)) as pilot:
        r = Replay(app, pilot)
        await r.until(lambda: r.shows("REPLAY PAUSED"))
        await r.until(lambda: any("D010" in line and "4711" in line and "REPLAY" not in line
                                  for line in r.text().splitlines()),
                      "the watch list did not show the recorded D010")
