"""Shared pieces of the benchmarks: the simulator process, CPU clocks, machine facts, result rows."""

from __future__ import annotations

import json
import os
import platform
import re
import resource
import selectors
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
LOOPBACK = "127.0.0.1"
_LISTENING = re.compile(r"listening robot=([\d.]+):(\d+) file=([\d.]+):(\d+)")


@dataclass
class Row:
    """One line of the results table: our figure beside the same-run baseline."""

    bench: str
    case: str
    value: float
    unit: str
    baseline: float | None = None
    baseline_label: str = ""
    goal: str = ""
    met: bool | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ratio(self) -> float | None:
        if self.baseline in (None, 0):
            return None
        return self.value / self.baseline

    def as_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["ratio"] = self.ratio
        return out


class SimProcess:
    """``bench.simproc`` in a child process (its CPU is not ours); addresses of its simulators.

    Stopped by closing its stdin, then SIGTERM, then SIGKILL, each with a deadline.
    """

    def __init__(self, count: int = 1, config: dict | None = None, faults: dict | None = None,
                 demo: bool = False, files: bool = False, max_seconds: float = 900.0) -> None:
        self.argv = [sys.executable, "-m", "bench.simproc", "--count", str(count),
                     "--config", json.dumps(config or {}), "--faults", json.dumps(faults or {}),
                     "--max-seconds", str(max_seconds)]
        if demo:
            self.argv.append("--demo")
        if files:
            self.argv.append("--files")
        self.count = count
        self.proc: subprocess.Popen | None = None
        self.addresses: list[tuple[int, int]] = []  # (robot port, file port)

    def __enter__(self) -> "SimProcess":
        self.proc = subprocess.Popen(self.argv, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE)
        deadline = time.monotonic() + 30.0 + self.count * 0.2
        fd = self.proc.stdout.fileno()
        sel = selectors.DefaultSelector()
        sel.register(fd, selectors.EVENT_READ)
        pending = b""
        try:
            while True:
                while b"\n" in pending:
                    raw, pending = pending.split(b"\n", 1)
                    line = raw.decode()
                    match = _LISTENING.match(line)
                    if match:
                        assert match.group(1) == LOOPBACK  # never anything but loopback
                        self.addresses.append((int(match.group(2)), int(match.group(4))))
                    elif line.strip() == "ready":
                        return self
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    raise RuntimeError("the benchmark simulator did not start in time")
                chunk = os.read(fd, 65536)
                if not chunk:
                    raise RuntimeError("the benchmark simulator exited: "
                                       + self.proc.stderr.read()[-2000:].decode(errors="replace"))
                pending += chunk
        except BaseException:
            self.__exit__(None, None, None)
            raise
        finally:
            sel.close()

    def cpu_seconds(self) -> float:
        """User + system CPU of the simulator process so far (Linux /proc)."""
        assert self.proc is not None
        return proc_cpu_seconds(self.proc.pid)

    def __exit__(self, *exc: object) -> None:
        proc = self.proc
        if proc is None:
            return
        try:
            if proc.stdin:
                proc.stdin.close()
        except OSError:
            pass
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.terminate()
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(5)
        for stream in (proc.stdout, proc.stderr):
            if stream:
                stream.close()


def proc_cpu_seconds(pid: int) -> float:
    """utime + stime of a process (all its threads) from /proc/PID/stat."""
    with open(f"/proc/{pid}/stat", "rb") as f:
        stat = f.read()
    fields = stat[stat.rindex(b")") + 2:].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / ticks


def cpu_now() -> float:
    """CPU seconds (user + system, all threads) of this process."""
    return time.process_time()


def user_now() -> float:
    """User-mode CPU seconds of this process: the interpreter's share, without the kernel's."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_utime


def machine() -> dict[str, Any]:
    model = platform.processor() or ""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
                break
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        from importlib.metadata import version
        textual = version("textual")
    except Exception:
        textual = "?"
    return {
        "nproc": os.cpu_count(),
        "cpu_model": model,
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "textual": textual,
        "date_utc": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "load_avg": list(os.getloadavg()),  # 1, 5 and 15 minutes, when the run starts
        "commit": commit(),
    }


def commit() -> str:
    """This tree's commit, '+' when tracked files differ from it (others' edits count too)."""
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "?"
    return f"{head}{'+' if dirty else ''}" if head else "?"


class Deadline:
    """A bound on a benchmark loop's wall time (every loop is bounded in count and time)."""

    def __init__(self, seconds: float) -> None:
        self.end = time.monotonic() + seconds

    def __bool__(self) -> bool:  # True while there is time left
        return time.monotonic() < self.end
