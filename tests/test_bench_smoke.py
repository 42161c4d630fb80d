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

ROOT = Path(__file__).resolve().parent.parent
# yrcom (the peer, the 'bench' extra) adds rows beside it where it is installed.
PEER = importlib.util.find_spec("yrcom") is not None
EXPECTED_ROWS = {"1 round trip": 8 + 3 * PEER, "2 snapshot": 9 + 2 * PEER, "3 bulk variables": 16,
                 "4 file transfer": 9 + 8 * PEER, "5 app cost": 2, "6 scale": 2, "7 start-up": 3,
                 "8 exporter": 8, "9 recording": 2, "10 late-duplicate defence": 3, "11 fleet view": 2,
                 "12 poll driver": 4}


def test_every_benchmark_runs_and_reports() -> None:
    done = subprocess.run([sys.executable, "-m", "bench", "--smoke", "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=240)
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
    assert counts == EXPECTED_ROWS
    # Outcomes the benchmarks measure that are not timings: fewest datagrams, no UI import.
    bulk = [r for r in report["rows"] if r["bench"] == "3 bulk variables" and r["unit"] == "datagrams"]
    assert bulk and all(r["met"] for r in bulk)
    startup = {r["case"]: r for r in report["rows"] if r["bench"] == "7 start-up"}
    assert all(r["extra"]["textual_imported"] is False for case, r in startup.items() if "status" in case)
