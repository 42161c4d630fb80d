"""What the CLI's tests share: the simulator on a thread, an isolated user, and one command run.

A CLI test module imports the fixtures it uses (``isolated`` is autouse once imported):

    from cli_helpers import ThreadedSim, isolated, run, sim  # noqa: F401 (fixtures)

    def test_status(sim, run):
        code, out, err = run("status", "--json")   # connection flags of ``sim`` appended
"""

from __future__ import annotations

import asyncio
import io
import os
import sys
import threading
from pathlib import Path
from typing import Callable, Iterator

import pytest

from hses_tui.cli import main
from hses_tui.sim import Faults, SimConfig, Simulator, serve

#: The flags a CLI test talks to the simulator with: short timeouts, one retry.
TIMING = ("--timeout", "0.3", "--file-timeout", "0.3", "--retries", "1")

#: A recording's sync flush in a test's recorder process (the product's: 2 s, record/writer.py).
TEST_FLUSH_S = 0.2


def hses_tui_argv(*argv: str, flush_s: float = TEST_FLUSH_S) -> list[str]:
    """``python -m hses_tui *argv`` as a process, its recordings flushed every ``flush_s``
    seconds: a test that waits for what is on disk waits 0.2 s a flush, not 2 (issue 14)."""
    code = ("import sys, hses_tui.record.writer as w; w.FLUSH_S = float(sys.argv[1]); "
            "from hses_tui.cli import main; raise SystemExit(main(sys.argv[2:]))")
    return [sys.executable, "-c", code, str(flush_s), *argv]


class ThreadedSim:
    """A RunningSimulator on 127.0.0.1 served by an event loop in a background thread."""

    def __init__(self, config: SimConfig) -> None:
        self.loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self._thread.start()
        self.running = self.call(serve(Simulator(config), "127.0.0.1", 0, 0, Faults()))

    def call(self, coro):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(10)

    @property
    def state(self):
        return self.running.state

    @property
    def counters(self):
        return self.running.counters

    def args(self, *timing: str) -> list[str]:
        """Connection flags for this simulator, then ``timing`` (default ``TIMING``)."""
        return ["--host", "127.0.0.1", "--port", str(self.running.robot_address[1]),
                "--file-port", str(self.running.file_address[1]), *(timing or TIMING)]

    def close(self) -> None:
        self.call(self.running.close())
        self.loop.call_soon_threadsafe(self.loop.stop)
        self._thread.join(10)
        self.loop.close()


@pytest.fixture(autouse=True)
def isolated(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> Path:
    """No user config (an empty one, returned), no HSES_TUI_* variable, a names cache of its own,
    and no terminal on stdin: an in-process run is a script, never asked to confirm (even -s)."""
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    for name in list(os.environ):
        if name.startswith("HSES_TUI_"):
            monkeypatch.delenv(name)
    config = tmp_path_factory.mktemp("config") / "config.toml"
    config.write_text("", encoding="utf-8")
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("cache")))
    return config


@pytest.fixture
def sim() -> Iterator[ThreadedSim]:
    threaded = ThreadedSim(SimConfig(motion=False))
    yield threaded
    threaded.close()


@pytest.fixture
def run(sim: ThreadedSim, capsys: pytest.CaptureFixture[str]) -> Callable[..., tuple[int, str, str]]:
    """run(subcommand..., flags...) -> (exit code, stdout, stderr), in process; the connection
    flags of ``sim`` appended (``connect=False``: none), ``timing`` instead of ``TIMING``."""
    def invoke(*argv: str, connect: bool = True, timing: tuple[str, ...] = ()) -> tuple[int, str, str]:
        code = main([*argv, *(sim.args(*timing) if connect else [])])
        out, err = capsys.readouterr()
        assert "Traceback" not in err
        return code, out, err
    return invoke


__all__ = ["TEST_FLUSH_S", "TIMING", "ThreadedSim", "hses_tui_argv", "isolated", "run", "sim"]
