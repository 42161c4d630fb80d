"""Run ``hses-tui`` under a pseudo-terminal (pty module) and count what it writes to the terminal."""

from __future__ import annotations

import fcntl
import os
import re
import select
import signal
import struct
import subprocess
import sys
import tempfile
import termios
import time
from pathlib import Path

from .common import ROOT, proc_cpu_seconds

_ESCAPES = re.compile(rb"\x1b(\[[0-?]*[ -/]*[@-~]|\][^\x07\x1b]*(\x07|\x1b\\)|[PX^_][^\x1b]*\x1b\\|[@-Z\\-_])")


def visible_text(raw: bytes) -> str:
    """The printable characters of a terminal byte stream (escape sequences removed)."""
    return _ESCAPES.sub(b"", raw).decode("utf-8", errors="replace")


class PtyApp:
    """``python -m hses_tui ARGS`` on a pty of ``columns`` x ``rows``; bytes read are counted.

    Config, audit log and downloads go to a temporary folder (nothing of the user's is touched).
    """

    def __init__(self, args: list[str], columns: int = 100, rows: int = 32,
                 entry: tuple[str, ...] = ("-m", "hses_tui"), env: dict[str, str | None] | None = None) -> None:
        self.args = args
        self.extra_env = env or {}
        self.entry = entry  # what follows the interpreter: the app, or a profiling wrapper
        self.columns, self.rows = columns, rows
        self.proc: subprocess.Popen | None = None
        self.master = -1
        self.bytes = 0
        self.tail = b""  # recent output, for finding text
        self.started = 0.0
        self._tmp = tempfile.TemporaryDirectory(prefix="hses-bench-")

    def __enter__(self) -> "PtyApp":
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", self.rows, self.columns, 0, 0))
        tmp = Path(self._tmp.name)
        env = dict(os.environ, TERM="xterm-256color", COLORTERM="truecolor", HOME=str(tmp),
                   XDG_CONFIG_HOME=str(tmp / "config"), XDG_STATE_HOME=str(tmp / "state"),
                   XDG_DATA_HOME=str(tmp / "data"), COLUMNS=str(self.columns), LINES=str(self.rows))
        env.pop("TEXTUAL", None)
        env.update({k: v for k, v in self.extra_env.items() if v is not None})
        for name, value in self.extra_env.items():
            if value is None:  # None removes a variable
                env.pop(name, None)
        argv = [sys.executable, *self.entry, *self.args, "--log-dir", str(tmp / "log"),
                "--download-dir", str(tmp)]
        self.started = time.perf_counter()
        self.proc = subprocess.Popen(argv, cwd=ROOT, stdin=slave, stdout=slave, stderr=slave, env=env,
                                     start_new_session=True, close_fds=True)
        os.close(slave)
        self.master = master
        return self

    def pump(self, seconds: float, until: bytes | None = None) -> bool:
        """Read output for up to ``seconds``; True as soon as ``until`` appears in the visible text."""
        end = time.perf_counter() + seconds
        while True:
            left = end - time.perf_counter()
            if left <= 0:
                return False
            ready, _, _ = select.select([self.master], [], [], min(left, 0.05))
            if ready:
                try:
                    chunk = os.read(self.master, 65536)
                except OSError:  # the child closed the terminal
                    return False
                if not chunk:
                    return False
                self.bytes += len(chunk)
                self.tail = (self.tail + chunk)[-65536:]
                if until is not None and until.decode() in visible_text(self.tail):
                    return True
            elif self.proc is not None and self.proc.poll() is not None:
                return False

    def cpu_seconds(self) -> float:
        assert self.proc is not None
        return proc_cpu_seconds(self.proc.pid)

    def __exit__(self, *exc: object) -> None:
        proc = self.proc
        try:
            if proc is not None and proc.poll() is None:
                try:
                    os.write(self.master, b"q")  # the app's own quit key
                except OSError:
                    pass
                end = time.perf_counter() + 5.0
                while proc.poll() is None and time.perf_counter() < end:
                    self.pump(0.1)
                if proc.poll() is None:
                    proc.send_signal(signal.SIGTERM)
                    end = time.perf_counter() + 5.0
                    while proc.poll() is None and time.perf_counter() < end:
                        self.pump(0.1)
                if proc.poll() is None:
                    proc.kill()
                    proc.wait(5)
        finally:
            if self.master >= 0:
                os.close(self.master)
                self.master = -1
            self._tmp.cleanup()
