"""The CLI's file commands end to end, an old checkout's and this one's, taking turns.

    git worktree add /tmp/hses-clifiles-before 4e50491
    python -m bench.experiments.ab_cli_files /tmp/hses-clifiles-before [--rounds 7]

``hses-tui files get BIG.BIN`` (1 MiB) and ``hses-tui backup`` of the 200 small jobs
(``*.JBI``: they and the simulator's few own jobs), each a process of its own (``python -m hses_tui``, the tree first on
``PYTHONPATH``), against one benchmark simulator in its own process (bench.simproc, this tree's).
Per case and tree: wall seconds and the process's CPU seconds (user + system), median and
min-max; the order of the two trees turns every round. Every run must exit 0; the downloaded
file is compared with the simulator's.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import ROOT, SimProcess
from bench.simproc import BIG_FILE, big_file


def _once(tree: Path, argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "hses_tui", *argv], cwd=tree,
                          env={**env, "PYTHONPATH": str(tree)}, capture_output=True, text=True,
                          timeout=300)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{tree}: {' '.join(argv)}: exit {done.returncode}: {done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("before", type=Path)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
    env["HSES_TUI_CONFIG"] = os.devnull
    trees = {"before": args.before.resolve(), "after": ROOT}
    expected = big_file()
    results: dict[str, dict[str, list[tuple[float, float]]]] = {}
    with SimProcess(files=True) as sim, tempfile.TemporaryDirectory() as scratch:
        robot, files = sim.addresses[0]
        where = ["--host", "127.0.0.1", "--port", str(robot), "--file-port", str(files)]
        cases = {"get 1 MiB": lambda d: ["files", "get", BIG_FILE, str(d), *where],
                 "backup 200 jobs": lambda d: ["backup", str(d), *where]}
        for number in range(args.rounds):
            order = list(trees) if number % 2 == 0 else list(reversed(trees))
            for case, argv in cases.items():
                for name in order:
                    folder = Path(scratch) / f"{name}-{number}"
                    folder.mkdir()
                    figure = _once(trees[name], argv(folder), env)
                    if case.startswith("get"):
                        assert (folder / BIG_FILE).read_bytes() == expected
                    else:
                        manifest = json.loads((folder / "MANIFEST.json").read_text("utf-8"))
                        saved = {e["name"] for e in manifest["files"]}
                        assert {f"J{n:04d}.JBI" for n in range(200)} <= saved
                        assert not manifest["failed"]
                    shutil.rmtree(folder)
                    results.setdefault(case, {}).setdefault(name, []).append(figure)
    print(f"load average {os.getloadavg()[0]:.1f}, {args.rounds} rounds")
    for case, by_tree in results.items():
        for name, figures in by_tree.items():
            walls, cpus = [w for w, _ in figures], [c for _, c in figures]
            print(f"{case:16} {name:6} wall {statistics.median(walls):.3f} s "
                  f"({min(walls):.3f}-{max(walls):.3f})  cpu {statistics.median(cpus):.3f} s "
                  f"({min(cpus):.3f}-{max(cpus):.3f})")
        ratio = (statistics.median(w for w, _ in by_tree["after"])
                 / statistics.median(w for w, _ in by_tree["before"]))
        print(f"{case:16} after / before wall {ratio:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
