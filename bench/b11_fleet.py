"""Benchmark 11, fleet view: the monitor (``hses-tui --fleet bench --interval 1``) under a
pseudo-terminal showing the overview of N simulated controllers polled at 1 Hz (N = 8, 64, 256;
smoke: 2), for a window once every line is filled: the app's CPU share of one core and the bytes
it writes to the terminal per second (what an SSH link carries). Goal at N = 64: < 25 % of a core,
< 8 KB/s.

The simulators (demo cells, axes moving, jobs running: lines change every second) run in their
own process (bench.simproc); the app is the real command with a generated config file
(``[fleet.bench]``). Baseline of each row: N = 8 in the same run (for N = 8 itself: the same app
with its poll paused is not available in the overview, so none).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from .b8_exporter import _config
from .common import Row, SimProcess
from .ptyapp import PtyApp, visible_text

NAME = "11 fleet view"
GOAL_CPU, GOAL_BYTES = 0.25, 8000


def measure(n: int, seconds: float) -> dict:
    with SimProcess(count=n, demo=True, config={"motion": True}) as sims, \
            tempfile.TemporaryDirectory() as folder:
        config = _config(Path(folder), sims.addresses)
        args = ["--fleet", "bench", "--interval", "1", "--config", str(config)]
        with PtyApp(args, columns=120, rows=40) as app:
            # Ready: the overview's header counts every controller; then settle while the model
            # detection of each one finishes (start-up, not steady state).
            if not app.pump(60.0 + n * 0.5, until=f"{n} controllers:".encode()):
                raise RuntimeError(f"the fleet view of {n} showed no header: "
                                   f"{visible_text(app.tail)[-500:]}")
            app.pump(5.0 + n * 0.02)
            cpu0, bytes0, sim0 = app.cpu_seconds(), app.bytes, sims.cpu_seconds()
            app.pump(seconds)
            cpu, written = app.cpu_seconds() - cpu0, app.bytes - bytes0
            sim_cpu = sims.cpu_seconds() - sim0
    return {"cpu_share": cpu / seconds, "bytes_per_s": written / seconds, "sim_cpu_share": sim_cpu / seconds}


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    sizes = (2,) if smoke else (8, 64, 256)
    seconds = 1.0 if smoke else 5.0 if quick else 10.0
    results = {n: measure(n, seconds) for n in sizes}
    base = results[sizes[0]]
    rows = []
    for n in sizes:
        r = results[n]
        goal = n == 64
        extra = {"seconds": seconds, "terminal": "120x40", "sim_cpu_percent": r["sim_cpu_share"] * 100}
        rows.append(Row(NAME, f"N = {n} at 1 Hz: app CPU, % of one core", r["cpu_share"] * 100, "%",
                        None if n == sizes[0] else base["cpu_share"] * 100, f"N = {sizes[0]}",
                        "< 25 %" if goal else "", (r["cpu_share"] < GOAL_CPU) if goal else None, extra))
        rows.append(Row(NAME, f"N = {n} at 1 Hz: terminal output", r["bytes_per_s"] / 1000, "KB/s",
                        None if n == sizes[0] else base["bytes_per_s"] / 1000, f"N = {sizes[0]}",
                        "< 8 KB/s" if goal else "", (r["bytes_per_s"] < GOAL_BYTES) if goal else None))
    return rows
