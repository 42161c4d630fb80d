"""The CLI's file commands run on the blocking driver (issue 14, transfers): no event loop, and
Ctrl-C / SIGTERM still end a transfer promptly and say truthfully what became of it
(cli/interrupts.py, blocks._Transfer._run_blocking). Real UDP against the simulator on a thread
(test_cli_commands.ThreadedSim), as a process where signals are concerned.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import ThreadedSim, isolated, sim  # noqa: F401 (fixtures)
from test_cli_commands import JOB
from test_cli_transfers import _wait_for, where

from hses_tui.cli.interrupts import DeferredInterrupts
from hses_tui.client import ClientConfig, Permissions
from hses_tui.client.blocking import BlockingClient, run
from hses_tui.protocol import LAST_BLOCK

ROOT = Path(__file__).resolve().parent.parent


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
    env["HSES_TUI_CONFIG"] = os.devnull
    return env


def test_the_file_commands_as_a_process_load_no_event_loop(sim, tmp_path: Path) -> None:
    """files ls / get / put / rm, backup and a read of names, one after the other in one
    process: each does its work, and asyncio is never imported."""
    job = tmp_path / "NEWJOB.JBI"
    job.write_bytes(JOB)
    got, folder = tmp_path / "got", tmp_path / "backup"
    got.mkdir()
    conn = where(sim)
    commands = [["files", "ls", "--json"], ["files", "get", "MASTER.JBI", str(got)],
                ["files", "put", str(job), "--allow-writes", "--yes"],
                ["files", "rm", "NEWJOB.JBI", "--allow-writes", "--yes"],
                ["backup", str(folder)], ["read", "PART_COUNT", "--json"]]
    body = ("import sys, json\nfrom hses_tui.cli import main\n"
            f"codes = [main(argv + {conn!r}) for argv in {commands!r}]\n"
            "print(json.dumps([codes, 'asyncio' in sys.modules]), file=sys.stderr)\n")
    env = _env()
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    done = subprocess.run([sys.executable, "-c", body], cwd=ROOT, capture_output=True, text=True,
                          timeout=120, env=env)
    assert json.loads(done.stderr.strip().splitlines()[-1]) == [[0] * 6, False], done.stderr
    assert (got / "MASTER.JBI").read_bytes() == sim.state.files.get("MASTER.JBI")
    assert ("load", "NEWJOB.JBI") in sim.counters.files and "NEWJOB.JBI" not in sim.state.files
    manifest = json.loads((folder / "MANIFEST.json").read_text("utf-8"))
    assert manifest["files"] and manifest["failed"] == []
    for entry in manifest["files"]:
        data = (folder / entry["name"]).read_bytes()
        assert data == sim.state.files.get(entry["name"])
        assert hashlib.sha256(data).hexdigest() == entry["sha256"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_upload_interrupted_after_its_last_block_is_outcome_unknown(sim, tmp_path: Path,
                                                                        sig) -> None:
    """The last data block is lost on its way (the simulator never sees it): the client cannot
    know whether it was stored, and says exactly that, once, and sends nothing again."""
    running = sim.running
    incoming = running._incoming

    def lose_the_last_block(port, data, addr) -> None:
        if port is running.file and int.from_bytes(data[12:16], "little") & LAST_BLOCK:
            running.faults.file_port_silent = True  # from this datagram on: dropped
        incoming(port, data, addr)

    running._incoming = lose_the_last_block
    source = tmp_path / "UP.JBI"
    source.write_bytes(b"/JOB\r\nNOP\r\n" + b"MOVJ VJ=10.00\r\n" * 400 + b"END\r\n")  # 14 blocks
    process = subprocess.Popen([sys.executable, "-m", "hses_tui", "files", "put", str(source),
                                "--allow-writes", *where(sim, "--file-timeout", "20")],
                               env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: running.faults.file_port_silent, process)
    process.send_signal(sig)
    _, err = process.communicate(timeout=30)
    err = " ".join(err.split())  # the error lines may be wrapped
    assert process.returncode == 130 and "Traceback" not in err
    assert ("OUTCOME UNKNOWN: upload UP.JBI: interrupted after the last block was sent: the "
            "controller may or may not have stored the file; list the files to check.") in err
    assert "nothing partial" not in err  # the transfer said what became of it; no second story
    assert "UP.JBI" not in sim.state.files and running.faults.stats["silent_drop"] == 1


def _client(sim: ThreadedSim) -> BlockingClient:
    return BlockingClient(ClientConfig("127.0.0.1", robot_port=sim.running.robot_address[1],
                                       file_port=sim.running.file_address[1], timeout=0.3,
                                       file_timeout=0.3), Permissions(writes=True))


def test_a_signal_while_a_block_is_handled_waits_for_the_next_read(sim, tmp_path: Path) -> None:
    """SIGINT raised inside a transfer's block handling (here its progress callback, in the
    main thread) is held to the next read of the socket: the transfer's record of what it sent
    is never cut in half, and the interrupt says how far it got."""
    data = b"/JOB\r\nNOP\r\n" + b"MOVJ VJ=10.00\r\n" * 400 + b"END\r\n"
    source = tmp_path / "UP.JBI"
    source.write_bytes(data)
    reported: list[int] = []

    def interrupt_at_block_5(done: int, total: int | None) -> None:
        reported.append(done)
        if len(reported) == 5:
            signal.raise_signal(signal.SIGINT)  # the handler runs here, in the callback

    with _client(sim) as client, pytest.raises(KeyboardInterrupt) as caught:
        with DeferredInterrupts() as interrupts:
            interrupts.attach(client)
            run(client.upload(source, "UP.JBI", interrupt_at_block_5))
    assert len(reported) == 5  # the callback returned; no further block was handled
    what = caught.value.args[0]
    assert str(what) == (f"upload UP.JBI: interrupted after {reported[-1]} of {len(data)} bytes; "
                         "the last block was never sent, so the controller did not store the file.")
    assert "UP.JBI" not in sim.state.files


def test_a_signal_as_the_last_ack_is_handled_lets_the_upload_finish(sim, tmp_path: Path) -> None:
    """Ctrl-C in the handling of the last block's ACK: the file is stored and the upload says
    so (it returns); the interrupt comes when the command ends, not as 'may or may not'."""
    data = b"/JOB\r\nNOP\r\n" + b"MOVJ VJ=10.00\r\n" * 400 + b"END\r\n"
    source = tmp_path / "UP.JBI"
    source.write_bytes(data)
    names: list[str] = []

    def interrupt_at_the_end(done: int, total: int | None) -> None:
        if done == total:
            signal.raise_signal(signal.SIGINT)

    with _client(sim) as client, pytest.raises(KeyboardInterrupt) as caught:
        with DeferredInterrupts() as interrupts:
            interrupts.attach(client)
            names.append(run(client.upload(source, "UP.JBI", interrupt_at_the_end)))
    assert names == ["UP.JBI"] and caught.value.args == ()
    assert sim.state.files.get("UP.JBI") == data


def test_the_progress_bar_is_updated_at_most_every_50_ms_and_always_at_the_end(monkeypatch) -> None:
    """A transfer calls its progress per block; rich's update costs 3 us (a tenth of a block at
    full speed): the bar takes at most one update per 50 ms, and the last one always."""
    import io
    import time

    from rich.progress import Progress

    from hses_tui.cli.output import progress_reporter

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setattr(sys, "stderr", Terminal())
    taken: list[tuple] = []
    update = Progress.update

    def spy(self, task, **fields) -> None:
        taken.append((fields.get("completed"), fields.get("total")))
        update(self, task, **fields)

    monkeypatch.setattr(Progress, "update", spy)
    blocks = 2190  # 1 MiB
    with progress_reporter("get BIG.BIN", True) as progress:
        start = time.monotonic()
        for number in range(1, blocks):
            progress(number * 479, None)
        progress(blocks * 479, blocks * 479)
        elapsed = time.monotonic() - start
    assert taken[-1] == (blocks * 479, blocks * 479)
    assert 2 <= len(taken) <= 2 + elapsed / 0.05  # the first, one per 50 ms, the last
