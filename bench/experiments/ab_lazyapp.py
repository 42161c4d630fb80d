"""The app's start before/after building each screen when first shown (hses_tui/tui/panes.py):
an old checkout's app and this one's, taking turns.

    git worktree add /tmp/hses-lazy-before <commit before the work>
    python -m bench.experiments.ab_lazyapp /tmp/hses-lazy-before [--rounds 9]

Two figures per tree, each a median over the rounds with its min-max, the trees' order turning
each round:
- ``pty``: ``hses-tui`` under a pseudo-terminal (bench/ptyapp.py, 100x32) against a benchmark
  simulator in its own process, from the process start to the first status painted (``SERVO ON``
  in the status bar): wall time, and the app's CPU at that moment (interpreter and imports
  included, the same in both trees). What an operator opening the app over SSH waits for.
- ``pilot``: what a pilot test pays to start the app: ``App.run_test`` on the in-process
  simulator (tests/sim_helpers.py) to the first status painted (the app's exit not counted); CPU of the
  process and wall time per start, the imports done before (a worker process per tree starts
  the app ``--starts`` times a round, after one start not counted).
Each tree runs with its own ``hses_tui`` first on ``sys.path`` (``python -P``, PYTHONPATH).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from bench.common import ROOT, SimProcess, machine, proc_cpu_seconds
from bench.ptyapp import PtyApp

READY_TEXT = b"SERVO ON"

PILOT = r'''
import asyncio, json, sys, tempfile, time
from pathlib import Path
tree, starts = sys.argv[1], int(sys.argv[2])
sys.path[:0] = [tree, tree + "/tests"]
from sim_helpers import running_sim
from hses_tui.config import Settings
from hses_tui.sim import SimConfig
from hses_tui.tui.app import HsesApp
from hses_tui.tui.screen_text import screen_text

async def start(folder):
    async with running_sim(SimConfig.demo_preset(motion=False)) as sim:
        host, port = sim.robot_address
        settings = Settings(name="cell", host=host, robot_port=port, file_port=sim.file_address[1],
                            interval=0.25, log_dir=folder / "log", download_dir=folder)
        app = HsesApp(settings)
        w0, c0 = time.perf_counter(), time.process_time()
        async with app.run_test(size=(100, 32)) as pilot:
            while app.status is None:
                await asyncio.sleep(0.002)
            await pilot.pause()  # painted
            w1, c1 = time.perf_counter(), time.process_time()
            assert "SERVO ON" in screen_text(app), screen_text(app)
        return w1 - w0, c1 - c0

async def main():
    folder = Path(tempfile.mkdtemp(prefix="ab-lazy-"))
    await start(folder)  # imports and caches: not counted
    for line in sys.stdin:
        out = [await start(folder) for _ in range(starts)]
        print(json.dumps(out), flush=True)
asyncio.run(main())
'''


def tree_env(tree: Path) -> dict[str, str | None]:
    return {"PYTHONPATH": str(tree), "PYTHONSAFEPATH": "1"}  # -P: the tree's package, not the cwd's


def pty_start(tree: Path, robot_port: int, file_port: int) -> tuple[float, float]:
    args = ["--host", "127.0.0.1", "--port", str(robot_port), "--file-port", str(file_port), "--interval", "0.25"]
    with PtyApp(args, env=tree_env(tree)) as app:
        if not app.pump(60.0, until=READY_TEXT):
            raise RuntimeError(f"{tree}: no status on screen within 60 s")
        assert app.proc is not None
        return time.perf_counter() - app.started, proc_cpu_seconds(app.proc.pid)


def summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="a worktree of the commit before the work")
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--starts", type=int, default=3, help="pilot starts per round and tree")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()
    trees = {"before": args.old.resolve(), "after": ROOT}
    print(machine(), flush=True)
    samples: dict[str, dict[str, list[float]]] = {t: {k: [] for k in ("pty_wall", "pty_cpu", "pilot_wall",
                                                                    "pilot_cpu")} for t in trees}
    workers = {t: subprocess.Popen([sys.executable, "-c", PILOT, str(path), str(args.starts)], cwd=str(path),
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                   env=dict(os.environ, XDG_CACHE_HOME=f"/tmp/ab-lazy-cache-{t}"))
               for t, path in trees.items()}
    try:
        with SimProcess(demo=True, config={"motion": False}) as sim:
            robot_port, file_port = sim.addresses[0]
            for tree in trees.values():
                pty_start(tree, robot_port, file_port)  # bytecode written once, as an install has it
            for n in range(args.rounds):
                order = list(trees) if n % 2 == 0 else list(reversed(trees))
                for name in order:
                    wall, cpu = pty_start(trees[name], robot_port, file_port)
                    samples[name]["pty_wall"].append(wall)
                    samples[name]["pty_cpu"].append(cpu)
                for name in order:
                    worker = workers[name]
                    assert worker.stdin is not None and worker.stdout is not None
                    worker.stdin.write("go\n")
                    worker.stdin.flush()
                    for wall, cpu in json.loads(worker.stdout.readline()):
                        samples[name]["pilot_wall"].append(wall)
                        samples[name]["pilot_cpu"].append(cpu)
                print(f"round {n + 1}/{args.rounds} done", flush=True)
    finally:
        for worker in workers.values():
            if worker.stdin is not None:
                worker.stdin.close()
            worker.wait(30)
    figures = {t: {k: summary(v) for k, v in s.items()} for t, s in samples.items()}
    print(f"{'figure':<12} {'before (median, min-max)':>28} {'after (median, min-max)':>28} {'after/before':>12}")
    for key in ("pty_wall", "pty_cpu", "pilot_wall", "pilot_cpu"):
        b, a = figures["before"][key], figures["after"][key]
        print(f"{key:<12} {b['median'] * 1000:>9.0f} ms ({b['min'] * 1000:.0f}-{b['max'] * 1000:.0f})"
              f"{'':>6} {a['median'] * 1000:>9.0f} ms ({a['min'] * 1000:.0f}-{a['max'] * 1000:.0f})"
              f"{'':>6} {a['median'] / b['median']:>8.2f}x")
    if args.json is not None:
        args.json.write_text(json.dumps({"machine": machine(), "figures": figures}, indent=2))


if __name__ == "__main__":
    main()
