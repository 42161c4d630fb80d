"""Concurrency and terminal faults (issue 5).

- A second client changes a variable while the operator has it open in the editor: on confirm
  the app re-reads, notices, says so and writes nothing (compare on confirm).
- Resize storms, 80x24 and 300x80 under pilot: every screen still renders the status bar.
- The terminal closing (SIGHUP) during a download, with the real app in a subprocess under a
  pty: the process exits, no file (partial or temporary) is left in the download folder.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import pty
import random
import signal
import sys
import time
from pathlib import Path
from typing import Any, AsyncIterator

from hses_tui.sim import Faults, SimConfig

from .common import Row, Scale, app_on, client_for, run_scenarios, simulator, wait_until
from .controller import big_job, files_in

REPO = Path(__file__).resolve().parents[1]


async def _open_editor(run: Any, address: str) -> None:
    await run.jump("variables", address)
    await run.until(lambda: run.app.panel("variables").selected() is not None
                    and str(run.app.panel("variables").selected()) == address, 10.0, f"{address} not selected")
    await run.press("e")
    await run.until(lambda: type(run.app.screen).__name__ == "VariableEditor", 5.0, "editor not open")


async def _edit_and_confirm(run: Any, new_value: str, meanwhile: Any = None) -> None:
    from textual.widgets import Input

    run.app.screen.query_one("#value", Input).value = new_value
    await run.press("enter")
    await run.until(lambda: type(run.app.screen).__name__ == "Confirm", 5.0, "no confirmation")
    if meanwhile is not None:
        await meanwhile()
    await run.pilot.click("#ok")
    await run.until(lambda: not run.app._busy, 10.0, "the write never finished")


async def concurrent_edit(folder: Path, scale: Scale) -> Row:
    done = "B005 open in the editor (writes armed); a second client writes B005 before the confirm"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        sim.state.b[5] = 11
        sim.state.b[6] = 12
        async with app_on(sim, folder, allow_writes=True) as run:
            await _open_editor(run, "B005")

            async def other_client_writes() -> None:
                async with client_for(sim, writes=True) as other:
                    await other.write_variable("B", 5, 99)

            await _edit_and_confirm(run, "77", other_client_writes)
            await run.until(lambda: any("changed on the controller meanwhile" in n for n in run.notes()), 5.0,
                            "the editor did not say so")
            f["notice"] = next(n for n in run.notes() if "meanwhile" in n)
            f["B005"] = sim.state.b[5]
            f["writes"] = list(sim.counters.writes)
            # Control: the same flow without interference writes exactly once.
            await _open_editor(run, "B006")
            await _edit_and_confirm(run, "66")
            await run.until(lambda: ("B006", 66) in sim.counters.writes, 5.0, "the normal write did not happen")
            f["writes after control"] = list(sim.counters.writes)
    ok = (f["B005"] == 99 and f["writes"] == [("B005", 99)]
          and f["writes after control"] == [("B005", 99), ("B006", 66)])
    return Row("concurrent change", done,
               f"app says {f['notice'][:70]!r}; B005 keeps the other client's 99; writes applied "
               f"{f['writes after control']} (control edit of B006 written once)", ok, f)


async def resize_storm(folder: Path, scale: Scale) -> Row:
    done = "60 random sizes 20x8..320x90, then 80x24 and 300x80 on every screen"
    f: dict[str, Any] = {"problems": []}
    from hses_tui.tui.app import PANELS

    rng = random.Random(5)
    async with simulator(SimConfig(motion=False, invalid_text=True)) as sim:
        async with app_on(sim, folder, size=(80, 24)) as run:
            storm = 60 if scale.slow_app_checks else 20
            for _ in range(storm):
                await run.pilot.resize_terminal(rng.randint(20, 320), rng.randint(8, 90))
                await run.pilot.pause()
            panels = list(enumerate(PANELS, 1))
            if not scale.slow_app_checks:  # quick run: two screens (one screenshot costs ~0.1 s)
                panels = [panels[0], panels[4]]
            f["screens"] = len(panels)
            for size in ((80, 24), (300, 80)):
                await run.pilot.resize_terminal(*size)
                for n, panel in panels:
                    await run.press(str(n))
                    await run.until(lambda: run.app.active_id == panel.SCREEN_ID, 5.0)
                    await run.until(lambda: "ONLINE" in run.bar(), 5.0, f"bar lost at {size} on {panel.SCREEN_ID}")
                    lines = run.text().splitlines()
                    if len(lines) > size[1] or any(len(line) > size[0] for line in lines):
                        f["problems"].append(f"{panel.SCREEN_ID} overflows {size}")
                    if "cell-fault" not in lines[0]:
                        f["problems"].append(f"{panel.SCREEN_ID} at {size}: no controller name")
            f["running"] = run.app.is_running
            f["sizes"] = storm
    ok = f["running"] and not f["problems"]
    return Row("resize storm", done,
               f"{f['sizes']} resizes; {f['screens']} screens at 80x24 and 300x80 show the status bar; "
               f"problems: {f['problems'] or 'none'}", ok, f)


def _read_pty(fd: int, sink: bytearray) -> None:
    try:
        data = os.read(fd, 65536)
    except OSError:
        return
    sink.extend(data)


class _PtyRun:
    """The real monitor in a child process under a pty, as an operator starts it."""

    def __init__(self, pid: int, fd: int) -> None:
        self.pid, self.fd = pid, fd
        self.out = bytearray()  # everything it wrote to the terminal
        self.status: int | None = None

    def _reaped(self) -> bool:
        done_pid, status = os.waitpid(self.pid, os.WNOHANG)
        if done_pid == self.pid:
            self.status = status
            return True
        return False

    async def exited(self, message: str) -> None:
        await wait_until(self._reaped, 10.0, message)

    @property
    def exit_code(self) -> int | None:
        return os.waitstatus_to_exitcode(self.status) if self.status is not None else None


@contextlib.asynccontextmanager
async def _app_under_pty(sim: Any, folder: Path, columns: int, *args: str) -> AsyncIterator[_PtyRun]:
    """``python -m hses_tui`` against ``sim`` on a pty; killed on the way out if still running."""
    host, port = sim.robot_address
    _, file_port = sim.file_address
    env = dict(os.environ, TERM="xterm-256color", COLUMNS=str(columns), LINES="30", HOME=str(folder),
               XDG_CONFIG_HOME=str(folder / "config"), PYTHONPATH=str(REPO))
    env.pop("TEXTUAL", None)
    pid, fd = pty.fork()
    if pid == 0:  # the child: the real monitor, as an operator starts it
        os.chdir(folder)
        os.execve(sys.executable, [sys.executable, "-m", "hses_tui", "--host", host, "--port", str(port),
                                   "--file-port", str(file_port), "--interval", "0.2", *args,
                                   "--log-dir", str(folder / "log")], env)
    run = _PtyRun(pid, fd)
    loop = asyncio.get_running_loop()
    loop.add_reader(fd, _read_pty, fd, run.out)
    try:
        yield run
    finally:
        loop.remove_reader(fd)
        if run.status is None:
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except OSError:
                pass
        os.close(fd)


async def sighup_during_download(folder: Path, scale: Scale) -> Row:
    done = "real app in a subprocess under a pty, downloading a 24 kB job slowly; SIGHUP mid-transfer"
    f: dict[str, Any] = {}
    downloads = folder / "downloads"
    downloads.mkdir(parents=True, exist_ok=True)
    # 16-byte blocks and 5 ms per request: the download takes several seconds.
    async with simulator(SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0)) as sim:
        sim.state.files.put("MASTER.JBI", big_job())
        async with _app_under_pty(sim, folder, 100, "--download-dir", str(downloads)) as app:
            # The monitor is up when the simulator has answered its status reads.
            await wait_until(lambda: sim.counters.executed.get((0x72, 0x01), 0) >= 2, 20.0, "the app never polled")
            os.write(app.fd, b"5")  # Files screen: it lists *.JBI by itself
            await wait_until(lambda: ("save", "MASTER.JBI") in sim.counters.files or any(
                True for _ in sim.sim.files.sessions) or b"MASTER.JBI" in app.out, 10.0, "no file list")
            await wait_until(lambda: b"MASTER.JBI" in app.out, 10.0, "file list not drawn")
            os.write(app.fd, b"d")  # download the selected (first) file: MASTER.JBI
            await wait_until(lambda: any(True for _ in sim.sim.files.sessions), 10.0, "download never started")
            blocks_before = sim.counters.received
            await wait_until(lambda: sim.counters.received > blocks_before + 20, 10.0, "download not progressing")
            f["in transfer when hung up"] = bool(sim.sim.files.sessions)
            t0 = time.monotonic()
            os.kill(app.pid, signal.SIGHUP)
            await app.exited("the app did not exit after SIGHUP")
            f["t_exit"] = time.monotonic() - t0
        out = app.out
        f["exit"] = app.exit_code
        f["files left"] = files_in(downloads)
        f["saves completed"] = [x for x in sim.counters.files if x[0] == "save"]
        f["traceback on screen"] = b"Traceback" in out
    ok = (f["in transfer when hung up"] and f["exit"] is not None and f["files left"] == []
          and not f["traceback on screen"])
    return Row("SIGHUP mid-download", done,
               f"exited in {f.get('t_exit', float('nan')):.2f} s (status {f['exit']}); files left in the "
               f"download folder: {len(f['files left'])}; traceback on screen: {f['traceback on screen']}", ok, f)


# Control sequences a hostile (or broken) controller could put into its text fields: set the
# terminal title (OSC 0 / 2), clear the screen, blink, and Rich markup.
HOSTILE_ALARM = b"\x1b]0;PWNALARM\x07[bold]BOLD[/bold]\x1b[31mRED"
HOSTILE_S = b"\x1b]2;PWNSVAR\x07\x1b[2J"
HOSTILE_JOB = b"\x1b[5mPWNJOB\x1b]0;PWNJOB\x07"
MARKERS = (b"\x1b]0;PWNALARM", b"\x1b]2;PWNSVAR", b"\x1b[5mPWNJOB", b"\x1b]0;PWNJOB")


def _hostile_text(sim: Any) -> None:
    sim.state.raise_alarm(4100, HOSTILE_ALARM, data=1)
    sim.state.s[3] = HOSTILE_S
    sim.state.job.job = HOSTILE_JOB


async def _run_cli(sim: Any, *args: str) -> bytes:
    _, port = sim.robot_address
    _, file_port = sim.file_address
    proc = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "hses_tui", "--host", "127.0.0.1", "--port", str(port), "--file-port", str(file_port),
        *args, stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.STDOUT,
        env=dict(os.environ, PYTHONPATH=str(REPO), COLUMNS="160", FORCE_COLOR="1"))
    out, _ = await asyncio.wait_for(proc.communicate(), 60)
    return out


async def escape_sequences_cli(folder: Path, scale: Scale) -> Row:
    done = "alarm name, job name and S003 hold ESC sequences (OSC title, clear screen, blink); CLI prints them"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        _hostile_text(sim)
        out = b""
        for args in (("alarms",), ("job",), ("read", "S003")):
            out += await _run_cli(sim, *args)
    f["raw sequences reaching the terminal"] = [m.decode("ascii", "replace") for m in MARKERS if m in out]
    f["names printed"] = all(w in out for w in (b"PWNALARM", b"PWNJOB", b"PWNSVAR"))
    ok = not f["raw sequences reaching the terminal"] and f["names printed"]
    return Row("ESC sequences (CLI)", done,
               f"controller's control sequences written raw to the terminal: "
               f"{len(f['raw sequences reaching the terminal'])} of {len(MARKERS)}", ok, f)


async def escape_sequences_app(folder: Path, scale: Scale) -> Row:
    done = "same hostile texts; the real app under a pty shows Dashboard and Alarms; S003 under pilot"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        _hostile_text(sim)
        async with _app_under_pty(sim, folder, 120) as app:
            await wait_until(lambda: sim.counters.executed.get((0x72, 0x01), 0) >= 2, 20.0, "the app never polled")
            await wait_until(lambda: b"PWNJOB" in app.out, 10.0, "job name never drawn")
            os.write(app.fd, b"2")
            await wait_until(lambda: b"PWNALARM" in app.out, 10.0, "alarm name never drawn")
            os.write(app.fd, b"q")
            await app.exited("the app did not quit")
        out = app.out
        # The S-variable path, under pilot (typing into a pty races the app's focus changes).
        async with app_on(sim, folder / "pilot") as run:
            await run.jump("variables", "S003")
            await run.until(lambda: "PWNSVAR" in run.text(), 10.0, "S003 never shown")
            shown = run.text()
            f["S003 row drawn"] = True
            f["S003 shown with visible symbols"] = "\u241b]2;PWNSVAR" in shown and "\x1b" not in shown
    raw = bytes(out)
    f["raw sequences reaching the terminal"] = [m.decode("ascii", "replace") for m in MARKERS if m in raw]
    ok = not f["raw sequences reaching the terminal"] and f["S003 shown with visible symbols"]
    return Row("ESC sequences (app)", done,
               f"controller's control sequences written raw to the terminal: "
               f"{len(f['raw sequences reaching the terminal'])} of {len(MARKERS)}", ok, f)


SCENARIOS = [concurrent_edit, resize_storm, sighup_during_download, escape_sequences_cli, escape_sequences_app]


async def terminal_rows(scale: Scale, folder: Path) -> list[Row]:
    return await run_scenarios(SCENARIOS, scale, folder)
