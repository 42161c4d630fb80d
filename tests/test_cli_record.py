"""``hses-tui watch``, ``record`` and ``replay --csv`` as a user runs them: real processes against
the simulator over loopback, the output read line by line as it comes."""

from __future__ import annotations

import asyncio
import csv
import io
import os
import sys

from cli_helpers import hses_tui_argv, isolated  # noqa: F401 (fixtures)
from sim_helpers import running_sim, wait_until

from hses_tui.cli import main
from hses_tui.record import Recording
from hses_tui.sim import Faults, SimConfig


class Lines:
    """A running ``hses-tui`` process whose stdout is read a line at a time."""

    def __init__(self, process: asyncio.subprocess.Process) -> None:
        self.process = process
        self.lines: list[str] = []

    @classmethod
    async def start(cls, *argv: str) -> "Lines":
        process = await asyncio.create_subprocess_exec(
            *hses_tui_argv(*argv), stdout=asyncio.subprocess.PIPE,
            stderr=asyncio.subprocess.PIPE, env=dict(os.environ))  # config and cache: the fixture's
        return cls(process)

    async def next(self, timeout: float = 30.0) -> str:
        line = await asyncio.wait_for(self.process.stdout.readline(), timeout)
        if not line:
            err = (await self.process.stderr.read()).decode()
            raise AssertionError(f"the output ended; stderr: {err}")
        self.lines.append(line.decode().rstrip("\n"))
        return self.lines[-1]

    async def finish(self, timeout: float = 60.0) -> tuple[int, str, str]:
        out, err = await asyncio.wait_for(self.process.communicate(), timeout)
        self.lines += out.decode().splitlines()
        return self.process.returncode, out.decode(), err.decode()


def sim_args(sim, *extra: str) -> list[str]:
    return ["--host", "127.0.0.1", "--port", str(sim.robot_address[1]),
            "--file-port", str(sim.file_address[1]), "--timeout", "0.2",
            "--retries", "1", *extra]


async def test_watch_csv_shows_a_write_made_in_the_middle(tmp_path) -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        st = sim.state
        st.d[10], st.b[10] = 7, 3
        st.set_variable("IO", 1001, 0)
        # B010 by its name in VARNAME.DAT; the header names each column where the controller does.
        watch = await Lines.start("watch", *sim_args(sim), "PART_COUNT", "D010", "IO1001", "--csv",
                                  "--interval", "0.05", "--count", "30")
        header = next(csv.reader([await watch.next()]))
        assert header[0] == "time" and header[1] == "B010 PART_COUNT" and header[-1] == "note"
        assert header[2].split()[0] == "D010" and header[3] == "IO1001"
        for _ in range(3):
            assert (await watch.next()).endswith(",3,7,0,")
        st.d[10] = -123456  # the known write, straight into the controller's state
        while not (await watch.next()).endswith(",3,-123456,0,"):
            pass
        code, _, err = await watch.finish()
    assert code == 0, err
    rows = list(csv.reader(io.StringIO("\n".join(watch.lines))))
    assert len(rows) == 31 and rows[0] == header
    d010 = [row[2] for row in rows[1:]]
    first_new = d010.index("-123456")
    assert first_new >= 3 and set(d010[:first_new]) == {"7"} and set(d010[first_new:]) == {"-123456"}
    times = [row[0] for row in rows[1:]]
    assert times == sorted(times) and len(set(times)) == 30  # one timestamped line per round


async def test_watch_changes_prints_only_changes_and_marks_a_lost_answer(tmp_path) -> None:
    faults = Faults()
    async with running_sim(SimConfig(motion=False), faults=faults) as sim:
        sim.state.d[10] = 1
        watch = await Lines.start("watch", *sim_args(sim), "D010", "--changes", "--jsonl", "--no-names",
                                  "--interval", "0.05", "--count", "4")
        first = await watch.next()
        assert '"values": {"D010": 1}' in first
        faults.robot_port_silent = True  # the controller stops answering
        gap = await watch.next()
        assert '"gap": "no answer"' in gap and "D010" not in gap
        faults.robot_port_silent = False
        again = await watch.next()  # the same value as before the gap: printed again, read fresh
        assert '"values": {"D010": 1}' in again
        sim.state.d[10] = 2
        assert '"values": {"D010": 2}' in await watch.next()
        code, _, err = await watch.finish()
    assert code == 3 and "without an answer" in err  # a gap happened: exit as for a timeout


async def test_watch_of_addresses_alone_asks_the_file_port_nothing(tmp_path) -> None:
    # As read: B010 is an address, its name only decorates (from the cached copy). watch asked
    # for the name files anyway and, the file port silent, waited out its timeouts first.
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.b[10] = 5
        first = await Lines.start("watch", *sim_args(sim), "PART_COUNT", "--count", "1")
        assert (await first.next()).endswith("B010=5")  # a name: the files downloaded, cached
        assert (await first.finish())[0] == 0
        sim.faults.file_port_silent = True
        before = sim.faults.stats["silent_drop"]
        watch = await Lines.start("watch", *sim_args(sim), "B010", "--csv", "--count", "1")
        assert next(csv.reader([await watch.next()]))[1] == "B010 PART_COUNT"  # the cached name
        code, _, err = await watch.finish()
    assert code == 0 and "file list failed" not in err, err
    assert sim.faults.stats["silent_drop"] == before  # not one datagram to the file port


def test_watch_refuses_a_typo_or_an_unknown_name(capsys) -> None:
    assert main(["watch", "--host", "127.0.0.1", "--port", "9", "Q000"]) == 2  # nothing sent
    assert "is not a variable address" in capsys.readouterr().err
    assert main(["watch", "--host", "127.0.0.1", "D010", "--count", "0"]) == 2
    assert main(["watch", "--host", "127.0.0.1", "--port", "9", "PART_COUNT", "--no-names"]) == 2
    assert "names need the name files" in capsys.readouterr().err


async def test_record_then_replay_csv_between_two_times(tmp_path) -> None:
    path = tmp_path / "cell.hsesrec"
    async with running_sim(SimConfig(motion=False)) as sim:
        st = sim.state
        st.tasks[0].job, st.tasks[0].line = b"WELD", 1
        rec = await Lines.start("record", *sim_args(sim), str(path), "--interval", "0.05",
                                "--duration", "60", "--watch", "PART_COUNT", "D010")

        def has(line: int) -> bool:
            try:
                return any((r.changes.get("job") or {}).get("line") == line
                           for r in Recording.open(path).rounds)
            except Exception:
                return False

        for line in (2, 3):
            await wait_until(lambda: has(line - 1), timeout=60)
            st.tasks[0].line = line
        await wait_until(lambda: has(3), timeout=60)
        rec.process.terminate()  # SIGTERM ends a recording like ctrl-c: the end is written
        code, _, err = await rec.finish()
    assert code == 130, err
    recording = Recording.open(path)
    assert recording.end and recording.end["end"] == "interrupted" and recording.note == ""
    assert recording.header["watch"][0] == {"address": "B010", "name": "PART_COUNT"}
    t2 = next(r.t for r in recording.rounds if (r.changes.get("job") or {}).get("line") == 2)
    t3 = next(r.t for r in recording.rounds if (r.changes.get("job") or {}).get("line") == 3)
    from hses_tui.record.export import clock_text
    out = io.StringIO()
    import contextlib
    with contextlib.redirect_stdout(out):
        assert main(["replay", str(path), "--csv", "--from", clock_text(t2)[11:], "--to",
                     clock_text(t3 - 0.001)[11:], "job", "B010"]) == 0
    rows = list(csv.reader(io.StringIO(out.getvalue())))
    assert rows[0] == ["time", "job", "line", "job_step", "speed", "B010 PART_COUNT", "note"]
    assert rows[1][1:3] == ["WELD", "2"] and {r[2] for r in rows[1:]} == {"2"}


async def test_a_recording_with_watched_values_says_the_link_as_it_was(tmp_path) -> None:
    # The watched values are read once before the first round (a refused address fails there):
    # the client was ONLINE before the session listened to it, and every round said OFFLINE.
    path = tmp_path / "cell.hsesrec"
    async with running_sim(SimConfig(motion=False)) as sim:
        rec = await Lines.start("record", *sim_args(sim), str(path), "--interval", "0.05",
                                "--duration", "1s", "--snapshot", "0.2", "--watch", "D010",
                                "D010", "--no-names")
        code, _, err = await rec.finish()
    assert code == 0, err
    out = io.StringIO()
    import contextlib
    with contextlib.redirect_stdout(out):
        assert main(["replay", str(path), "--csv", "link", "D010"]) == 0
    links = {row[1] for row in list(csv.reader(io.StringIO(out.getvalue())))[1:]}
    assert links == {"ONLINE"}, out.getvalue()
    # one variable asked twice is watched once (the header listed it twice, each round read it twice)
    assert Recording.open(path).header["watch"] == [{"address": "D010"}]


def test_replay_refuses_what_is_not_a_recording(tmp_path, capsys) -> None:
    bogus = tmp_path / "x.hsesrec"
    bogus.write_text("hello")
    assert main(["replay", str(bogus), "--csv"]) == 2
    assert "not a hses-tui recording" in capsys.readouterr().err
    assert main(["replay", str(tmp_path / "missing"), "--csv"]) == 2


async def test_record_on_a_full_disk_stops_with_exit_2_and_keeps_what_was_flushed(tmp_path) -> None:
    import resource
    import signal

    def small_disk() -> None:  # in the child: a file-size limit fails write() as a full disk does
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (6000, 6000))

    path = tmp_path / "full.hsesrec"
    async with running_sim(SimConfig.demo_preset(motion=True)) as sim:
        process = await asyncio.create_subprocess_exec(
            *hses_tui_argv("record", *sim_args(sim), str(path), "--interval", "0.05",
                           "--snapshot", "0.5", "--duration", "120"), stdout=asyncio.subprocess.PIPE,
            stderr=asyncio.subprocess.PIPE, preexec_fn=small_disk)
        out, err = await asyncio.wait_for(process.communicate(), 150)
    text = err.decode()
    assert process.returncode == 2, text
    assert "recording stopped: cannot write" in text and "free space or choose another folder" in text
    assert "Traceback" not in text
    rec = Recording.open(path)
    assert len(rec) > 5 and rec.note  # everything flushed before the disk filled up is there
