"""Benchmark 9, recording: ``hses-tui record`` at 10 Hz against a demo cell (job running, axes
moving, alarms now and then), as the real command in its own process.

Measured over the window: the recorder's CPU (/proc) beside the same rounds read by a process
that writes nothing (the reads alone: what recording adds is the difference), and the file's
bytes per hour, extrapolated from the window (a short run: the figure is window bytes x 3600 /
window seconds), beside an idle cell (nothing moves: only snapshots and round-trip changes).
Outcomes checked: the file reads back with a round for (nearly) every 10 Hz round of the window.
"""

from __future__ import annotations

import gzip
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import LOOPBACK, ROOT, Deadline, Row, SimProcess, proc_cpu_seconds

NAME = "9 recording"
INTERVAL = 0.1

#: The baseline: the recorder's session with the same reads at the same pace, written nowhere.
READS_ONLY = """
import asyncio, sys
from hses_tui.client import ClientConfig, HSESClient
from hses_tui.record import RoundReader, parse_targets
from hses_tui.session import ControllerSession

async def main():
    async with HSESClient(ClientConfig("127.0.0.1", int(sys.argv[1]), int(sys.argv[2]))) as client:
        session = ControllerSession("bench", client, interval=float(sys.argv[3]))
        reader = RoundReader(client, parse_targets(["D000", "B000-B003"]))
        session.register("record", lambda c: reader.read_rest())
        print("started", flush=True)
        await session.run()

asyncio.run(main())
"""


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.send_signal(signal.SIGINT)  # the recorder writes its end record and exits
        try:
            process.wait(30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(30)
    for stream in (process.stdout, process.stderr):
        if stream:
            stream.close()


def measure(seconds: float, moving: bool, record: bool) -> dict:
    config = {"motion": True} if moving else {"motion": False}
    with SimProcess(count=1, demo=moving, config=config) as sims, tempfile.TemporaryDirectory() as folder:
        robot, file = sims.addresses[0]
        path = Path(folder) / "bench.hsesrec"
        empty = Path(folder) / "config.toml"
        empty.write_text("")
        env = dict(os.environ, HSES_TUI_CONFIG=str(empty))
        if record:
            argv = [sys.executable, "-m", "hses_tui", "record", "--host", LOOPBACK, "--port", str(robot),
                    "--file-port", str(file), str(path), "--interval", str(INTERVAL),
                    "--watch", "D000", "B000-B003"]
        else:
            argv = [sys.executable, "-c", READS_ONLY, str(robot), str(file), str(INTERVAL)]
        process = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        try:
            warm = Deadline(60.0)
            if record:
                while not (path.exists() and path.stat().st_size > 0):  # the header is on disk
                    if not warm or process.poll() is not None:
                        raise RuntimeError(f"the recorder did not start: {process.stderr.read()[-2000:]}")
                    time.sleep(0.05)  # pacing of the start-up check, not synchronisation
            else:
                if "started" not in process.stdout.readline():
                    raise RuntimeError(f"the reads-only loop did not start: {process.stderr.read()[-2000:]}")
            time.sleep(1.0)  # let the first round, detection and imports pass (warm-up)
            size0 = path.stat().st_size if record else 0
            cpu0, t0 = proc_cpu_seconds(process.pid), time.perf_counter()
            window = Deadline(seconds)
            while window:
                time.sleep(0.1)  # the measured process runs on its own; we only wait out the window
                if process.poll() is not None:
                    raise RuntimeError(f"the process ended early: {process.stderr.read()[-2000:]}")
            cpu, wall = proc_cpu_seconds(process.pid) - cpu0, time.perf_counter() - t0
        finally:
            _stop(process)
        out = {"cpu_share": cpu / wall, "wall": wall}
        if record:
            from hses_tui.record import Recording

            size = path.stat().st_size
            rec = Recording.open(path)
            first = rec.index_at(rec.start + 1.0) if rec.rounds else 0
            raw = len(gzip.decompress(path.read_bytes()))
            out.update(bytes_per_hour=(size - size0) / wall * 3600, file_bytes=size,
                       json_bytes=raw, records=len(rec), rounds=rec.end["rounds"] if rec.end else None,
                       ended=bool(rec.end), first=first)
    return out


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    seconds = 2.0 if smoke else 10.0 if quick else 30.0
    moving = measure(seconds, moving=True, record=True)
    reads = measure(seconds, moving=True, record=False)
    idle = measure(seconds, moving=False, record=True)
    if not (moving["ended"] and idle["ended"]):
        raise RuntimeError("a recording has no end record after SIGINT")
    expected = (seconds + 1.0) / INTERVAL
    if moving["rounds"] < 0.5 * expected:
        raise RuntimeError(f"only {moving['rounds']} rounds recorded, about {expected:.0f} expected")
    mb = 1024 * 1024
    return [
        Row(NAME, "record at 10 Hz, moving cell: CPU", moving["cpu_share"] * 100, "% core",
            reads["cpu_share"] * 100, "same reads, nothing written", "", None,
            {"window_s": moving["wall"], "rounds": moving["rounds"], "records": moving["records"]}),
        Row(NAME, "record at 10 Hz, moving cell: bytes per hour (extrapolated)",
            moving["bytes_per_hour"] / mb, "MB/h", idle["bytes_per_hour"] / mb, "idle cell", "", None,
            {"window_s": moving["wall"], "gzip_ratio": moving["json_bytes"] / max(moving["file_bytes"], 1),
             "idle_records": idle["records"], "idle_rounds": idle["rounds"]}),
    ]
