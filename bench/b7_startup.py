"""Benchmark 7, start-up: ``hses-tui status`` to its output and ``hses-tui --demo`` to the first
rendered controller data, each beside a same-run baseline (the bare interpreter; the smallest
Textual app). Also the modules the scripting CLI imports: it must not import textual.

Issue 14 adds the peer: a one-shot yrcom 0.3.1 script (import, open, ``read_status()``, print it
as JSON, close) beside ``hses-tui status --json``, taking turns. Goal: ours <= the script.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from . import goals
from .common import ROOT, Row, SimProcess
from .ptyapp import PtyApp

NAME = "7 start-up"
READY_TEXT = b"SERVO ON"

_COUNT_MODULES = """
import sys
from hses_tui.cli import main
rc = main(sys.argv[1:])
mods = sys.modules
print(json.dumps({"rc": rc, "modules": len(mods), "textual": any(m == "textual" or m.startswith("textual.") for m in mods),
                  "rich": "rich" in mods, "asyncio": "asyncio" in mods}), file=sys.stderr)
"""


def bytecode_env(cache: str | None) -> dict[str, str | None]:
    """Start-up with compiled bytecode (``cache``: a PYTHONPYCACHEPREFIX folder, filled once, as an
    installed package has) or with hses_tui compiled from source on every start (None: an editable
    checkout under PYTHONDONTWRITEBYTECODE=1; the standard library keeps its bytecode)."""
    if cache is None:
        return {"PYTHONDONTWRITEBYTECODE": "1", "PYTHONPYCACHEPREFIX": None}
    return {"PYTHONDONTWRITEBYTECODE": None, "PYTHONPYCACHEPREFIX": cache}


def _env(extra: dict[str, str | None]) -> dict[str, str]:
    env = dict(os.environ)
    for name, value in extra.items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    return env


def wall(argv: list[str], extra: dict[str, str | None]) -> float:
    t0 = time.perf_counter()
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, timeout=60, env=_env(extra))
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{argv[2:]} failed: {done.stderr.decode(errors='replace')[-500:]}")
    return elapsed


def median_of(repeats: int, fn) -> float:
    return statistics.median(fn() for _ in range(repeats))


def modules(args: list[str]) -> dict:
    done = subprocess.run([sys.executable, "-c", "import json\n" + _COUNT_MODULES, *args], cwd=ROOT,
                          capture_output=True, timeout=60, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{args}: {done.stderr[-500:]}")
    return json.loads(done.stderr.strip().splitlines()[-1])


def to_first_data(args: list[str], extra: dict[str, str | None]) -> float:
    with PtyApp(args, env=extra) as app:
        if not app.pump(60.0, until=READY_TEXT):
            raise RuntimeError(f"{args}: no data on screen within 60 s")
        return time.perf_counter() - app.started


class _Minimal(PtyApp):
    """The smallest Textual app under the same pty (bench/minimal_app.py)."""

    def __enter__(self):  # type: ignore[override]
        import os
        import fcntl
        import struct
        import termios

        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", self.rows, self.columns, 0, 0))
        env = dict(_env(self.extra_env), TERM="xterm-256color", COLORTERM="truecolor")
        self.started = time.perf_counter()
        self.proc = subprocess.Popen([sys.executable, "-m", "bench.minimal_app"], cwd=ROOT, stdin=slave,
                                     stdout=slave, stderr=slave, env=env, start_new_session=True)
        os.close(slave)
        self.master = master
        return self


def minimal_first_paint(extra: dict[str, str | None]) -> float:
    with _Minimal([], env=extra) as app:
        if not app.pump(60.0, until=READY_TEXT):
            raise RuntimeError("the minimal Textual app showed nothing within 60 s")
        return time.perf_counter() - app.started


def _peer_script(robot_port: int) -> list[str] | None:
    try:
        import yrcom  # noqa: F401
    except ImportError:
        return None
    return [sys.executable, "-c",
            "import json, yrcom\n"
            f"c = yrcom.HsesClient('127.0.0.1', port={robot_port}, timeout=0.5)\n"
            "c.open()\nprint(json.dumps(c.read_status(), indent=2))\nc.close()\n"]


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    repeats = 1 if smoke else 2 if quick else 7
    py = sys.executable
    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="hses-bench-pyc-") as cache, \
            SimProcess(config={"motion": False}) as sim:
        robot_port, file_port = sim.addresses[0]
        target = ["--host", "127.0.0.1", "--port", str(robot_port), "--file-port", str(file_port)]
        mods = modules(["status", *target])
        mods_json = modules(["status", "--json", *target])
        variants = [("", bytecode_env(cache)), (", hses_tui not compiled", bytecode_env(None))]
        for label, extra in variants[1:] if smoke else variants:  # smoke: no cache to fill
            if extra["PYTHONPYCACHEPREFIX"] == cache:  # fill the cache once, as an install does
                wall([py, "-m", "hses_tui", "status", *target], extra)
                to_first_data(["--demo"], extra)
                minimal_first_paint(extra)
            bare = median_of(repeats, lambda: wall([py, "-c", "pass"], extra))
            peer = _peer_script(robot_port)
            if peer is not None and not label:
                wall(peer, extra)  # its bytecode is the installed package's; ours is filled above
                ours_json, theirs = [], []
                for _ in range(repeats):  # in turns
                    ours_json.append(wall([py, "-m", "hses_tui", "status", "--json", *target], extra))
                    theirs.append(wall(peer, extra))
                o, p = statistics.median(ours_json), statistics.median(theirs)
                rows.append(Row(NAME, "hses-tui status --json beside a one-shot yrcom script", o * 1000,
                                "ms", p * 1000, "yrcom 0.3.1 script", goals.STARTUP.text, goals.STARTUP.met(o / p),
                                {"ours_range_ms": f"{min(ours_json) * 1000:.0f}-{max(ours_json) * 1000:.0f}",
                                 "yrcom_range_ms": f"{min(theirs) * 1000:.0f}-{max(theirs) * 1000:.0f}",
                                 "asyncio_imported": mods_json.get("asyncio")}))
            status = median_of(repeats, lambda: wall([py, "-m", "hses_tui", "status", *target], extra))
            status_json = median_of(repeats, lambda: wall([py, "-m", "hses_tui", "status", "--json", *target], extra))
            bare_textual = median_of(repeats, lambda: minimal_first_paint(extra))
            demo = median_of(repeats, lambda: to_first_data(["--demo"], extra))
            rows += [
                Row(NAME, f"hses-tui status (table) to output{label}", status * 1000, "ms", bare * 1000,
                    "python -c pass", extra={"modules": mods["modules"], "textual_imported": mods["textual"],
                                             "rich_imported": mods["rich"]}),
                Row(NAME, f"hses-tui status --json to output{label}", status_json * 1000, "ms", bare * 1000,
                    "python -c pass", "no textual import", not mods_json["textual"] and not mods["textual"],
                    {"modules": mods_json["modules"], "textual_imported": mods_json["textual"],
                     "rich_imported": mods_json["rich"]}),
                Row(NAME, f"hses-tui --demo to first data{label}", demo * 1000, "ms", bare_textual * 1000,
                    "smallest Textual app to first paint"),
            ]
    return rows
