"""Benchmark 5, the app's cost: the monitor under a pseudo-terminal, polling at 10 Hz (``--interval
0.1``) a demo cell whose axes move, for 30 s (quick: 4 s): CPU share of one core and bytes written
to the terminal per second (what an SSH link carries). Goal: < 10 % of a core, < 8 KB/s.

The simulator runs in its own process (``hses-tui --demo`` would count its CPU as the app's);
the baseline is the same app with the poll paused (space), i.e. the cost of just being open.
Also the start: process start to the first status painted (wall, and the app's CPU then), beside
the smallest Textual app's first paint; the A/B against an older tree is
bench/experiments/ab_lazyapp.py.
"""

from __future__ import annotations

import statistics
import time

from .common import Row, SimProcess
from .ptyapp import PtyApp

NAME = "5 app cost"
READY_TEXT = b"SERVO ON"  # shown in the status bar once the first status has been read


def measure(robot_port: int, file_port: int, seconds: float, pause: bool) -> dict:
    args = ["--host", "127.0.0.1", "--port", str(robot_port), "--file-port", str(file_port), "--interval", "0.1"]
    with PtyApp(args) as app:
        if not app.pump(30.0, until=READY_TEXT):
            raise RuntimeError("the app showed no controller data within 30 s")
        if pause:
            import os

            os.write(app.master, b" ")
        app.pump(1.0)  # settle: first full render of every widget is start-up, not steady state
        cpu0, bytes0 = app.cpu_seconds(), app.bytes
        app.pump(seconds)
        cpu, written = app.cpu_seconds() - cpu0, app.bytes - bytes0
        return {"cpu_share": cpu / seconds, "bytes_per_s": written / seconds}


def start_up(robot_port: int, file_port: int) -> tuple[float, float]:
    """From the process start to the first status painted: wall seconds, and the app's CPU then
    (interpreter and imports included; the screens are built when first shown, tui/panes.py)."""
    args = ["--host", "127.0.0.1", "--port", str(robot_port), "--file-port", str(file_port), "--interval", "0.1"]
    with PtyApp(args) as app:
        if not app.pump(60.0, until=READY_TEXT):
            raise RuntimeError("the app showed no controller data within 60 s")
        return time.perf_counter() - app.started, app.cpu_seconds()


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    from .b7_startup import minimal_first_paint  # the smallest Textual app, same pty

    seconds = 1.0 if smoke else 4.0 if quick else 30.0
    repeats = 1 if smoke else 3 if quick else 7
    with SimProcess(demo=True, config={"motion": True}) as sim:
        robot_port, file_port = sim.addresses[0]
        polling = measure(robot_port, file_port, seconds, pause=False)
        paused = measure(robot_port, file_port, min(seconds, 10.0), pause=True)
        starts = [start_up(robot_port, file_port) for _ in range(repeats)]
        minimal = statistics.median(minimal_first_paint({}) for _ in range(repeats))
    wall = statistics.median(w for w, _ in starts)
    cpu = statistics.median(c for _, c in starts)
    return [
        Row(NAME, "start to first status painted", wall * 1000, "ms", minimal * 1000,
            "smallest Textual app to first paint", extra={"cpu_ms": round(cpu * 1000), "repeats": repeats,
                                                          "range_ms": f"{min(w for w, _ in starts) * 1000:.0f}-"
                                                                      f"{max(w for w, _ in starts) * 1000:.0f}"}),
        Row(NAME, "CPU, % of one core (10 Hz, axes moving)", polling["cpu_share"] * 100, "%",
            paused["cpu_share"] * 100, "same app, poll paused", "< 10 %", polling["cpu_share"] < 0.10,
            {"seconds": seconds, "terminal": "100x32"}),
        Row(NAME, "terminal output", polling["bytes_per_s"] / 1000, "KB/s", paused["bytes_per_s"] / 1000,
            "same app, poll paused", "< 8 KB/s", polling["bytes_per_s"] < 8000),
    ]
