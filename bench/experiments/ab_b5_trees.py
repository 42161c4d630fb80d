"""Benchmark 5's polling and paused figures for several trees, taking turns (trust, 2026-12-15).

    git worktree add /tmp/hses-b5-before <commit before the work>
    python -m bench.experiments.ab_b5_trees /tmp/hses-b5-before . [--seconds 15] [--rounds 2]

Each round runs ``bench.b5_app.measure`` in each tree in turn (its own process, the tree's
directory first on ``sys.path``, the demo simulator of that tree): the app polling at 10 Hz with
the axes moving for ``--seconds``, then paused (the baseline, at most 10 s). One line per run:
CPU share of one core and terminal bytes per second, each with its ratio to the paused baseline
measured in the same run (the figure to compare on a loaded machine).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

RUN = r"""
import json, sys
from bench.b5_app import measure
from bench.common import SimProcess
seconds = float(sys.argv[1])
with SimProcess(demo=True, config={"motion": True}) as sim:
    robot_port, file_port = sim.addresses[0]
    polling = measure(robot_port, file_port, seconds, pause=False)
    paused = measure(robot_port, file_port, min(seconds, 10.0), pause=True)
print(json.dumps({"polling": polling, "paused": paused}))
"""


def one_run(tree: Path, seconds: float) -> str:
    # ``-c``: the working directory (the tree) comes first on sys.path, before an installed copy.
    done = subprocess.run([sys.executable, "-c", RUN, str(seconds)], cwd=tree, capture_output=True, text=True)
    if done.returncode:
        return f"failed: {done.stderr.strip().splitlines()[-1:]}"
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    poll, paused = figures["polling"], figures["paused"]
    cpu, base_cpu = poll["cpu_share"] * 100, paused["cpu_share"] * 100
    out, base_out = poll["bytes_per_s"] / 1000, paused["bytes_per_s"] / 1000
    return (f"CPU {cpu:.1f} % (paused {base_cpu:.1f} %, {cpu / max(base_cpu, 0.01):.2f}x)  "
            f"output {out:.2f} KB/s (paused {base_out:.2f}, {out / max(base_out, 0.001):.2f}x)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("trees", nargs="+", type=Path)
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    for round_ in range(args.rounds):
        for tree in args.trees:
            print(f"{round_} {tree}: {one_run(tree.resolve(), args.seconds)}", flush=True)


if __name__ == "__main__":
    main()
