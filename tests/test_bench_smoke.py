"""Keeps the benchmarks working: ``python -m bench --smoke --json`` runs each one for a moment.

No timing assertions: the figures of a smoke run mean nothing. What is asserted is that every
benchmark ran to the end (each checks its own outcomes: values read back, bytes downloaded, the
app showing data) and reported every row it promises, with finite figures.
"""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# yrcom (the peer, the 'bench' extra) adds rows beside it where it is installed.
PEER = importlib.util.find_spec("yrcom") is not None
EXPECTED_ROWS = {"1 round trip": 8 + 3 * PEER, "2 snapshot": 9 + 2 * PEER, "3 bulk variables": 16,
                 "4 file transfer": 9 + 8 * PEER, "5 app cost": 3, "6 scale": 2, "7 start-up": 3,
                 "8 exporter": 8, "9 recording": 2, "10 late-duplicate defence": 3, "11 fleet view": 2,
                 "12 poll driver": 4}


@pytest.mark.parametrize("bench", list(EXPECTED_ROWS))
def test_every_benchmark_runs_and_reports(bench: str) -> None:
    # One benchmark per test, so the workers share them out (issue 14: 48 s in one test before).
    done = subprocess.run([sys.executable, "-m", "bench", "--smoke", "--json", "--only", bench.split()[0]],
                          cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout)
    assert report["failures"] == {}
    assert report["machine"]["nproc"] >= 1 and report["machine"]["python"]
    counts: dict[str, int] = {}
    for row in report["rows"]:
        counts[row["bench"]] = counts.get(row["bench"], 0) + 1
        assert math.isfinite(row["value"]) and row["value"] >= 0, row
        if row["baseline"] is not None:
            assert math.isfinite(row["baseline"]), row
    assert counts == {bench: EXPECTED_ROWS[bench]}
    # Outcomes the benchmarks measure that are not timings: fewest datagrams, no UI import.
    if bench == "3 bulk variables":
        bulk = [r for r in report["rows"] if r["unit"] == "datagrams"]
        assert bulk and all(r["met"] for r in bulk)
    if bench == "7 start-up":
        startup = {r["case"]: r for r in report["rows"]}
        assert all(r["extra"]["textual_imported"] is False for case, r in startup.items() if "status" in case)


def test_the_smoke_run_covers_every_benchmark() -> None:
    sys.path.insert(0, str(ROOT))
    from bench.run import BENCHMARKS

    assert sorted(BENCHMARKS, key=int) == [name.split()[0] for name in EXPECTED_ROWS]


def test_the_readme_table_prints_from_a_saved_run() -> None:
    # bench/table.py: README.md's Performance table from a saved full run (bench/results.json),
    # its "met" computed from bench/goals.py: the suite's line turns on the 3-minute goal.
    def table(seconds: int) -> str:
        done = subprocess.run([sys.executable, "-m", "bench", "--show", "bench/results.json", "--markdown",
                               "--suite-seconds", str(seconds)], cwd=ROOT, capture_output=True, text=True,
                              timeout=60)
        assert done.returncode == 0, done.stderr[-3000:]
        return done.stdout

    quick, slow = table(179), table(181)
    assert quick.startswith("Machine: ") and "| what | ours | peer / baseline (same run) | goal | met |" in quick
    lines = [line for line in quick.splitlines() if line.startswith("| ")][1:]
    assert len(lines) >= 10 and all(line.rsplit("|", 2)[1].strip() for line in lines)
    suite = [next(line for line in out.splitlines() if "test command" in line) for out in (quick, slow)]
    assert suite[0].endswith("| ≤ 3 min | yes |") and suite[1].endswith("| ≤ 3 min | no |")
