"""Recordings: rounds read from the simulator over loopback, written, cut off, read back.

The recording test drives the simulator's state between rounds and stamps each round with a
known time, so the file's content is exact; the SIGKILL test runs the real ``hses-tui record``
process and kills it mid-recording.
"""

from __future__ import annotations

import asyncio
import gzip
import io
import os
import signal
import sys
from pathlib import Path

import pytest
from cli_helpers import hses_tui_argv
from sim_helpers import running_sim, wait_until

from hses_tui.client import ClientConfig, HSESClient
from hses_tui.record import (NotARecording, Recorder, Recording, RecordingError, RecordingWriter,
                             RoundReader, parse_targets)
from hses_tui.record.export import cell, columns_of, parse_time, write_csv
from hses_tui.record.timeline import next_alarm, next_change, timeline
from hses_tui.sim import Faults, SimConfig

T0 = 1_800_000_000.0  # the rounds' wall-clock stamps: T0 + 0.1 s per round


def client_for(sim, timeout: float = 0.3, retries: int = 1) -> HSESClient:
    host, port = sim.robot_address
    return HSESClient(ClientConfig(host, port, sim.file_address[1], timeout=timeout, retries=retries))


async def record_a_job_with_an_alarm(path: Path, faults: Faults | None = None) -> dict:
    """WELD runs lines 1-8, alarm 4107 at line 5 (playback stops), 3 rounds later it is reset and
    the job goes on; D010 counts 1 at line 7. Returns the round numbers of what happened."""
    async with running_sim(SimConfig(motion=False), faults=faults) as sim:
        st = sim.state
        st.set_mode("PLAY", remote=True)
        st.set_servo(True)
        st.tasks[0].job, st.tasks[0].line = b"WELD", 1
        st.running = True
        async with client_for(sim) as client:
            reader = RoundReader(client, parse_targets(["D010", "B000"]))
            writer = RecordingWriter(path, {"controller": "cell3", "interval": 0.1,
                                            "watch": [{"address": "D010"}, {"address": "B000"}]})
            recorder = Recorder(writer, snapshot_s=1.0)
            n = 0
            marks: dict[str, int] = {}

            async def round_() -> None:
                nonlocal n
                recorder.add(T0 + 0.1 * n, await reader.read())
                n += 1

            for line in range(1, 9):
                st.tasks[0].line = line
                if line == 5:
                    marks["alarm"] = n
                    st.raise_alarm(4107, "OUT OF RANGE")
                    for _ in range(3):
                        await round_()
                    st.reset_alarms()
                    st.running = True
                    marks["reset"] = n
                if line == 7:
                    st.d[10] = 1
                    marks["d010"] = n
                await round_()
            marks["idle"] = n
            for _ in range(5):  # nothing changes: nothing but a moving round trip is written
                await round_()
            marks["rounds"] = n
            recorder.close()
    return marks


async def test_a_recorded_job_with_an_alarm_reads_back_round_by_round(tmp_path) -> None:
    path = tmp_path / "cell3.hsesrec"
    marks = await record_a_job_with_an_alarm(path)
    rec = Recording.open(path)
    assert rec.note == "" and rec.end is not None and rec.end["end"] == "stopped"
    assert rec.header["controller"] == "cell3"
    state = rec.state_at(rec.index_at(T0 + 0.1 * marks["alarm"]))
    assert cell(state, "alarm") == 1 and cell(state, "running") == 0 and cell(state, "line") == 5
    assert cell(state, "alarms") == "4107 OUT OF RANGE" and cell(state, "job") == "WELD"
    before = rec.state_at(rec.index_at(T0 + 0.1 * (marks["alarm"] - 1)))
    assert cell(before, "alarm") == 0 and cell(before, "running") == 1 and cell(before, "line") == 4
    after = rec.state_at(rec.index_at(T0 + 0.1 * marks["reset"]))
    assert cell(after, "alarm") == 0 and cell(after, "alarms") == "" and cell(after, "line") == 5
    assert cell(rec.state_at(len(rec) - 1), "D010") == 1
    events = [(e.kind, e.text) for e in timeline(rec)]
    assert ("alarm", "raised 4107 OUT OF RANGE (sub 0)") in events
    assert ("alarm", "cleared 4107 OUT OF RANGE") in events
    assert ("status", "RUNNING off") in events and ("status", "ALARM on") in events
    alarm_round = next_alarm(rec, 0)
    assert rec.rounds[alarm_round].t == pytest.approx(T0 + 0.1 * marks["alarm"])
    changed = next_change(rec, 0, "D010")
    assert rec.rounds[changed].t == pytest.approx(T0 + 0.1 * marks["d010"])
    # Changes only: the idle rounds add at most a round-trip figure, never a repeated value.
    idle = [r for r in rec.rounds if r.t >= T0 + 0.1 * marks["idle"] - 1e-6 and not r.snapshot]
    assert all(set(r.changes) <= {"rtt_ms"} for r in idle)
    assert len(rec) < marks["rounds"]


async def test_a_lost_round_is_a_gap_never_the_old_values(tmp_path) -> None:
    path = tmp_path / "gap.hsesrec"
    faults = Faults()
    async with running_sim(SimConfig(motion=False), faults=faults) as sim:
        sim.state.d[10] = 42
        async with client_for(sim, timeout=0.05, retries=0) as client:
            reader = RoundReader(client, parse_targets(["D010"]))
            recorder = Recorder(RecordingWriter(path, {"watch": [{"address": "D010"}]}), 60.0)
            recorder.add(T0, await reader.read())
            faults.robot_port_silent = True
            recorder.add(T0 + 1, await reader.read())
            faults.robot_port_silent = False
            recorder.add(T0 + 2, await reader.read())
            recorder.close()
    rec = Recording.open(path)
    states = [state for _, state in rec.states()]
    assert [cell(s, "D010") for s in states] == [42, None, 42]
    assert [cell(s, "line") is None for s in states] == [False, True, False]
    out = io.StringIO()
    write_csv(out, rec, columns_of(rec, ["D010"]))
    rows = out.getvalue().splitlines()
    assert rows[0] == "time,D010,note"
    assert [r.split(",")[1:] for r in rows[1:]] == [["42", ""], ["", "no answer"], ["42", ""]]


def test_a_file_cut_anywhere_reads_up_to_the_cut(tmp_path) -> None:
    path = tmp_path / "cut.hsesrec"
    clock = iter(range(10_000))
    writer = RecordingWriter(path, {"controller": "x"}, flush_s=5, clock=lambda: next(clock))
    recorder = Recorder(writer, snapshot_s=2.0)
    for i in range(60):
        recorder.add(T0 + i * 0.1, {"status": [i // 7, 0], "job": {"name": "J", "line": i, "step": 0, "speed": 1}})
    recorder.close()
    data = path.read_bytes()
    full = Recording.open(path)
    assert len(full) == 60 and full.note == ""
    seen = 0
    header_end = next(n for n in range(len(data)) if _readable(path, data[:n]))
    assert header_end < 200  # the header is flushed at once
    for cut in range(header_end, len(data), max(1, len(data) // 97)):
        path.write_bytes(data[:cut])
        part = Recording.open(path)  # never raises once the header is there
        assert part.note  # the reader says the file is cut off
        assert len(part) >= seen  # a longer prefix never holds fewer rounds
        seen = len(part)
        for i, r in enumerate(part.rounds):
            assert r.t == full.rounds[i].t
        if part.rounds:
            assert part.state_at(len(part) - 1) == full.state_at(len(part) - 1)
    assert seen > 40
    path.write_bytes(data[:5])
    with pytest.raises(NotARecording):
        Recording.open(path)
    # A damaged byte in the middle: what came before is kept, the note says so.
    broken = bytearray(data)
    broken[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(broken))
    damaged = Recording.open(path)
    assert damaged.note and 0 < len(damaged) < 60
    # One gzip member per snapshot: zcat / gzip read the whole file as one stream.
    assert gzip.decompress(data).count(b"\n") == 1 + 60 + 1


def _readable(path: Path, data: bytes) -> bool:
    path.write_bytes(data)
    try:
        Recording.open(path)
    except NotARecording:
        return False
    return True


def test_the_file_rotates_at_its_size_and_each_part_stands_alone(tmp_path) -> None:
    path = tmp_path / "rot.hsesrec"
    writer = RecordingWriter(path, {"controller": "x"}, max_bytes=4096, keep=2)
    recorder = Recorder(writer, snapshot_s=1.0)
    rng = __import__("random").Random(1)
    for i in range(3000):
        recorder.add(T0 + i * 0.1, {"torque": [rng.randrange(-100, 100) for _ in range(8)]})
    recorder.close()
    assert writer.rotations >= 3
    parts = [path, path.with_name("rot.hsesrec.1"), path.with_name("rot.hsesrec.2")]
    assert all(p.exists() for p in parts) and not path.with_name("rot.hsesrec.3").exists()
    for p in parts:
        assert p.stat().st_size < 4096 + 8192  # rotated at the first snapshot past the size
        part = Recording.open(p)
        assert part.rounds[0].snapshot and part.header["controller"] == "x"
    newest, older = Recording.open(parts[0]), Recording.open(parts[1])
    assert older.stop < newest.start


def test_an_existing_file_is_never_overwritten(tmp_path) -> None:
    path = tmp_path / "kept.hsesrec"
    path.write_bytes(b"precious")
    with pytest.raises(RecordingError, match="exists"):
        RecordingWriter(path, {})
    assert path.read_bytes() == b"precious"


def test_a_full_disk_keeps_what_was_flushed(tmp_path) -> None:
    # A file-size limit makes write() fail with EFBIG like ENOSPC would, in a child process.
    path = tmp_path / "full.hsesrec"
    code = f"""
import resource, signal, sys, time
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (6000, 6000))
from hses_tui.record import Recorder, RecordingError, RecordingWriter
import random
rng = random.Random(2)
writer = RecordingWriter({str(path)!r}, {{"controller": "x"}}, flush_s=1e-9)
recorder = Recorder(writer, snapshot_s=5.0)
try:
    for i in range(100000):
        recorder.add({T0} + i * 0.1, {{"torque": [rng.randrange(-100, 100) for _ in range(8)]}})
except RecordingError as exc:
    writer.abandon()
    print("STOPPED", i, exc)
    sys.exit(0)
sys.exit(1)
"""
    import subprocess
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "STOPPED" in done.stdout and "free space or choose another folder" in done.stdout
    written = int(done.stdout.split()[1])
    rec = Recording.open(path)
    assert rec.note and len(rec) >= written - 1 and len(rec) > 50


def test_times_are_read_the_operators_way() -> None:
    import datetime as dt
    start = dt.datetime(2026, 12, 14, 22, 50, 30).timestamp()
    assert parse_time("+90", start) == start + 90 and parse_time("+2m", start) == start + 120
    assert parse_time("22:51", start) == dt.datetime(2026, 12, 14, 22, 51).timestamp()
    assert parse_time("22:50", start) == dt.datetime(2026, 12, 14, 22, 50).timestamp()  # this minute
    assert parse_time("03:12", start) == dt.datetime(2026, 12, 15, 3, 12).timestamp()  # the next night
    assert parse_time("2026-12-14T23:00:05", start) == dt.datetime(2026, 12, 14, 23, 0, 5).timestamp()
    for bad in ("25:00", "3h", "yesterday"):
        with pytest.raises(ValueError):
            parse_time(bad, start)


async def test_a_recording_process_killed_with_sigkill_leaves_a_readable_file(tmp_path) -> None:
    path = tmp_path / "killed.hsesrec"
    (tmp_path / "none.toml").write_text("", encoding="utf-8")
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.d[10] = 1
        (_, port), (_, file_port) = sim.robot_address, sim.file_address
        process = await asyncio.create_subprocess_exec(  # the file port: its name files, not a timeout
            *hses_tui_argv("record", "--host", "127.0.0.1", "--port", str(port), "--file-port",
                           str(file_port), str(path), "--interval", "0.05", "--watch", "D010"),
            stdout=asyncio.subprocess.DEVNULL, stderr=asyncio.subprocess.PIPE,
            env={**os.environ, "HSES_TUI_CONFIG": str(tmp_path / "none.toml")})
        try:
            def on_disk(value: int):
                assert process.returncode is None, f"the recorder exited ({process.returncode})"
                try:
                    rec = Recording.open(path)
                except NotARecording:
                    return False
                return any((r.changes.get("values") or {}).get("D010") == value for r in rec.rounds)

            await wait_until(lambda: on_disk(1), timeout=60, message="first flush never came")
            sim.state.d[10] = 2  # a change while recording: on disk within one flush period
            await wait_until(lambda: on_disk(2), timeout=60, message="the change was not flushed")
            before = len(Recording.open(path))
        finally:
            if process.returncode is None:
                process.send_signal(signal.SIGKILL)
            await process.wait()
    assert process.returncode == -signal.SIGKILL
    rec = Recording.open(path)
    assert rec.end is None and rec.note  # no end record: the reader says it was cut off
    assert len(rec) >= before
    values = [cell(state, "D010") for _, state in rec.states()]
    assert values[0] == 1 and 2 in values and values[values.index(2):] == [2] * (len(values) - values.index(2))


def _json_values():
    from hypothesis import strategies as st

    scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(allow_nan=True),
                        st.text(max_size=20))
    return st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=14),
                                                          st.dictionaries(st.text(max_size=8), inner, max_size=6)),
                        max_leaves=30)


def _hostile_records():
    from hypothesis import strategies as st

    keys = st.sampled_from(["t", "snap", "status", "job", "alarms", "pulse", "cartesian", "torque",
                            "values", "link", "rtt_ms", "lost", "end", "other"])
    return st.lists(st.dictionaries(keys, _json_values(), max_size=8), max_size=12)


def test_a_hostile_file_is_read_checked_and_exported_without_a_crash(tmp_path) -> None:
    import json
    from hypothesis import HealthCheck, given, settings as hsettings
    from hypothesis import strategies as st

    from hses_tui.record.export import columns_of, write_csv

    @hsettings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(_hostile_records(), st.dictionaries(st.sampled_from(["controller", "interval", "encoding", "group",
                                                                "watch", "host"]), _json_values()))
    def check(records, header) -> None:
        path = tmp_path / "hostile.hsesrec"
        lines = [json.dumps({"format": "hses-tui recording", **header})]
        for n, r in enumerate(records):
            if n % 2 == 0 and "t" not in r:
                r = {"t": T0 + n, **r}
            lines.append(json.dumps(r))
        path.write_bytes(gzip.compress(("\n".join(lines) + "\n").encode()))
        rec = Recording.open(path)
        out = io.StringIO()
        write_csv(out, rec, columns_of(rec))
        timeline(rec)
        for i in range(len(rec)):
            state = rec.state_at(i)
            for column in columns_of(rec):
                cell(state, column)
        if len(rec):
            next_change(rec, 0, "line")
            next_alarm(rec, 0)

    check()


def test_a_gzip_bomb_stops_at_the_limit(tmp_path) -> None:
    from hses_tui.record.reader import decompress_tolerant

    data = gzip.compress(b'{"format": "hses-tui recording"}\n' + b" " * 5_000_000)
    text, note = decompress_tolerant(data, limit=1_000_000)
    assert len(text) == 1_000_000 and "larger than" in note


def test_the_session_recorder_marks_a_round_that_ended_early_as_lost(tmp_path) -> None:
    from types import SimpleNamespace

    from hses_tui import protocol as P
    from hses_tui.record.session_feed import PANEL, SessionRecorder
    from hses_tui.session import AlarmsRead, PanelRead, ReadFailed, StatusRead

    listeners, reads = [], {}
    session = SimpleNamespace(client=object(), link="ONLINE", subscribe=listeners.append,
                              unsubscribe=listeners.remove, register=reads.__setitem__,
                              unregister=lambda key: reads.pop(key, None))
    clock = iter(T0 + n for n in range(100))
    path = tmp_path / "app.hsesrec"
    feed = SessionRecorder(session, Recorder(RecordingWriter(path, {}), 60.0), wall=lambda: next(clock))
    assert PANEL in reads and listeners
    alarm = P.Alarm(4107, 0, 1, P.Text(b"x"), P.Text(b"OUT OF RANGE"))
    status = P.Status.from_flags(alarm=True, play=True)
    data = {"job": {"name": "WELD", "line": 5, "step": 0, "speed": 10000}}

    def send(update) -> None:
        for listener in list(listeners):
            listener(update)

    send(StatusRead(status, 1.0, 0.0))
    send(AlarmsRead((alarm,), 0.0))
    send(PanelRead(PANEL, data, 0.0))  # a whole round
    send(StatusRead(status, 1.0, 0.1))
    send(ReadFailed("alarms", "no answer to the alarm read", 0.1))  # the round ends here
    send(StatusRead(status, 1.0, 0.2))
    send(PanelRead(PANEL, data, 0.2))
    send(ReadFailed("status", "no answer to the status read", 0.3))
    # The alarm bit just cleared, the alarm read (one round after) fails, the round goes on:
    send(StatusRead(P.Status.from_flags(play=True), 1.0, 0.4))
    send(ReadFailed("alarms", "no answer to the alarm read", 0.4))
    send(PanelRead(PANEL, data, 0.4))
    feed.close()
    states = [s for _, s in Recording.open(path).states()]
    assert [cell(s, "alarms") for s in states] == ["4107 OUT OF RANGE", None, None, None, None]
    assert [s.get("lost") for s in states] == [None, "no answer to the alarm read", None,
                                               "no answer to the status read", None]
    assert [cell(s, "line") for s in states] == [5, None, 5, None, 5]
    assert PANEL not in reads and not listeners  # detached when closed


def test_a_silence_longer_than_a_snapshot_period_is_nothing_known(tmp_path) -> None:
    # The recorder writes a snapshot every snapshot_s even when nothing changes; a longer silence
    # (the recorder was stopped, the machine asleep) is not "unchanged".
    path = tmp_path / "silence.hsesrec"
    recorder = Recorder(RecordingWriter(path, {"interval": 0.5, "snapshot_s": 10.0}), 10.0)
    fields = {"status": [0x48, 0x40], "job": {"name": "J", "line": 1, "step": 0, "speed": 100}}
    for t in (T0, T0 + 10, T0 + 20, T0 + 80, T0 + 90):
        recorder.add(t, fields)
    recorder.close()
    rec = Recording.open(path)
    assert rec.silent_after == 12.0 and not rec.silent_at(T0 + 31) and rec.silent_at(T0 + 33)
    out = io.StringIO()
    write_csv(out, rec, ["line"])
    rows = [r.split(",") for r in out.getvalue().splitlines()[1:]]
    assert [r[1:] for r in rows] == [["1", ""], ["1", ""], ["1", ""], ["", "nothing recorded"],
                                     ["1", ""], ["1", ""]]


async def test_under_packet_loss_a_recorded_value_is_the_true_one_or_not_known(tmp_path) -> None:
    # 10 % of datagrams lost each way, duplicates and reordering: the client retries reads; what
    # reaches the file for a round is that round's value of D010, or the round is marked lost.
    path = tmp_path / "lossy.hsesrec"
    faults = Faults(loss=0.1, duplicate=0.1, reorder=0.1, seed=12)
    async with running_sim(SimConfig(motion=False), faults=faults) as sim:
        # A 20 ms timeout and no pause before the retry (loopback answers in well under 1 ms):
        # the same losses and retries, without waiting 50 ms + 50 ms through each (issue 14).
        host, port = sim.robot_address
        async with HSESClient(ClientConfig(host, port, sim.file_address[1], timeout=0.02, retries=1,
                                           retry_delay=0.0)) as client:
            reader = RoundReader(client, parse_targets(["D010"]))
            recorder = Recorder(RecordingWriter(path, {"watch": [{"address": "D010"}]}), 5.0)
            truth = []
            for n in range(120):
                sim.state.d[10] = n  # the known value of this round, straight into the controller
                recorder.add(T0 + n * 0.1, await reader.read())
                truth.append(n)
            recorder.close()
    rec = Recording.open(path)
    seen = {}
    for r, state in rec.states():
        seen[round((r.t - T0) * 10)] = cell(state, "D010")
    assert seen, "nothing was recorded"
    lost = [n for n, v in seen.items() if v is None]
    good = {n: v for n, v in seen.items() if v is not None}
    assert all(v == truth[n] for n, v in good.items()), {n: v for n, v in good.items() if v != truth[n]}
    assert len(good) > 40 and lost  # the loss shows as gaps, the rest as the true values


async def test_a_non_finite_r_variable_is_recorded_as_strict_json_and_shown_as_such(tmp_path) -> None:
    import json

    path = tmp_path / "nan.hsesrec"
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.set_variable("R", 0, float("nan"))
        sim.state.set_variable("R", 1, float("-inf"))
        async with client_for(sim) as client:
            recorder = Recorder(RecordingWriter(path, {}), 60.0)
            recorder.add(T0, await RoundReader(client, parse_targets(["R000-R001"])).read())
            recorder.add(T0 + 1, {"rtt_ms": float("inf")})  # whatever the source, the file stays JSON
            recorder.close()
    for line in gzip.decompress(path.read_bytes()).splitlines():
        json.loads(line, parse_constant=lambda c: pytest.fail(f"{c} in the file"))
    rec = Recording.open(path)
    state = rec.state_at(0)
    assert cell(state, "R000") == {"value": None, "non_finite": "NaN"}
    out = io.StringIO()
    write_csv(out, rec, ["R000", "R001"])
    assert out.getvalue().splitlines()[1].split(",")[1:] == ["NaN", "-Infinity", ""]


def test_changes_before_a_quiet_spell_are_on_disk_a_flush_period_later(tmp_path) -> None:
    # A burst of changes, then nothing changes: the burst must not wait for the next snapshot.
    path = tmp_path / "quiet.hsesrec"
    now = {"t": 0.0}
    writer = RecordingWriter(path, {}, flush_s=2.0, clock=lambda: now["t"])
    recorder = Recorder(writer, snapshot_s=60.0)
    for n in range(5):
        now["t"] = 0.1 * n
        recorder.add(T0 + 0.1 * n, {"job": {"name": "J", "line": n, "step": 0, "speed": 1}})
    on_disk = lambda: [cell(s, "line") for _, s in Recording.open(path).states()]  # noqa: E731
    assert on_disk() != [0, 1, 2, 3, 4]  # the burst is still in the compressor (flush_s not over)
    for n in range(5, 30):  # quiet rounds: the same values
        now["t"] = 0.1 * n
        recorder.add(T0 + 0.1 * n, {"job": {"name": "J", "line": 4, "step": 0, "speed": 1}})
    assert on_disk() == [0, 1, 2, 3, 4]  # flushed 2 s later, the writer still open
    recorder.close()
