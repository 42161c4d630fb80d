"""Controller faults (issue 5): restarts in the middle of a poll, a download and an upload; a
controller that answers every request with an error; one whose file port is silent; hostile file
names; invalid Shift-JIS in alarm names and S variables. Client and app (pilot) together.
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path
from typing import Any

from hses_tui.client import NoAnswer, TransferError, Unreachable
from hses_tui.protocol import ControllerError
from hses_tui.sim import Faults, SimConfig

from . import fidelity, transfers
from .common import Row, Scale, app_on, client_for, run_scenarios, simulator

BIG = "BIG.JBI"


def big_job(size: int = 24_000) -> bytes:
    """A loadable job (/JOB, NOP, END) of about ``size`` bytes: many blocks at 64 bytes a block."""
    lines = [b"/JOB", b"//NAME BIG", b"NOP"]
    n, total = 0, sum(len(x) + 2 for x in lines)
    while total < size:
        lines.append(b"MOVJ C%05d VJ=10.00" % n)
        total += len(lines[-1]) + 2
        n += 1
    lines.append(b"END")
    return b"\r\n".join(lines) + b"\r\n"


def files_in(folder: Path) -> list[str]:
    """Every file below ``folder`` (hidden temporary ones too)."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


async def restart_mid_poll(folder: Path, scale: Scale) -> Row:
    done = "app polling at 10 Hz; controller silent 3 s, comes back with servo OFF (power cycle)"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False)) as sim:
        sim.state.servo = True
        async with app_on(sim, folder) as run:
            await run.until(lambda: "SERVO ON" in run.bar() and "STALE" not in run.bar(), 5.0)
            t0 = time.monotonic()
            # OFFLINE comes ~1.5 s into a silence (3 reads unanswered at the default timeout): a
            # silence of just 1.5 s raced it and the controller was back before OFFLINE was due.
            restart = asyncio.get_running_loop().create_task(sim.restart(silent_for=3.0, power_cycle=True))
            await run.until(lambda: "OFFLINE" in run.bar(), 10.0, "OFFLINE never shown")
            f["t_offline"] = time.monotonic() - t0
            await run.until(lambda: "STALE" in run.bar(), 10.0, "STALE never shown")
            f["t_stale"] = time.monotonic() - t0
            # While silent, the old "SERVO ON" may still be on screen, but only marked STALE.
            fresh_wrong = 0
            while not restart.done():
                bar = run.bar()
                if "SERVO ON" in bar and "STALE" not in bar and "OFFLINE" not in bar:
                    fresh_wrong += 1
                await run.until(lambda: True)
            await restart
            t1 = time.monotonic()
            await run.until(lambda: "SERVO OFF" in run.bar() and "ONLINE" in run.bar()
                            and "STALE" not in run.bar(), 10.0, "new state never shown")
            f["t_recover"] = time.monotonic() - t1
            f["old state shown as fresh"] = fresh_wrong
    ok = f["old state shown as fresh"] == 0
    return Row("restart mid-poll", done,
               f"OFFLINE shown {f['t_offline']:.2f} s, STALE {f['t_stale']:.2f} s; new state (SERVO OFF) "
               f"shown {f['t_recover']:.2f} s after restart; old data shown as fresh: {fresh_wrong}", ok, f)


async def restart_mid_download(folder: Path, scale: Scale) -> Row:
    done = f"download of a {len(big_job())} B job in 64 B blocks; controller restarts after 2 kB"
    f: dict[str, Any] = {}
    dest = folder / "dl"
    dest.mkdir(parents=True, exist_ok=True)
    async with simulator(SimConfig(motion=False, file_block_size=64)) as sim:
        data = big_job()
        sim.state.files.put(BIG, data)
        loop = asyncio.get_running_loop()
        tasks: list[asyncio.Task[None]] = []

        def progress(done_bytes: int, total: int | None) -> None:
            if done_bytes >= 2000 and not tasks:
                tasks.append(loop.create_task(sim.restart(silent_for=1.5)))

        async with client_for(sim) as client:
            t0 = time.monotonic()
            try:
                await client.download(BIG, dest, progress)
                f["first attempt"] = "completed (restart missed)"
            except (TransferError, NoAnswer) as exc:
                f["first attempt"] = type(exc).__name__
            f["t_fail"] = time.monotonic() - t0
            f["files after failure"] = files_in(dest)
            if tasks:
                await tasks[0]
            path = await client.download(BIG, dest)
            f["second attempt bytes equal"] = path.read_bytes() == data
            f["files after retry"] = files_in(dest)
    ok = (bool(tasks) and f["files after failure"] == [] and f["second attempt bytes equal"]
          and f["files after retry"] == [BIG])
    return Row("restart mid-download", done,
               f"first attempt: {f['first attempt']} after {f['t_fail']:.2f} s, files left: "
               f"{len(f['files after failure'])}; operator's retry: identical bytes "
               f"{f['second attempt bytes equal']}, files {f['files after retry']}", ok, f)


async def restart_mid_upload(folder: Path, scale: Scale) -> Row:
    done = "upload of a 24 kB job (479 B blocks); controller restarts after 2 kB"
    f: dict[str, Any] = {}
    src = folder / "UP.JBI"
    folder.mkdir(parents=True, exist_ok=True)
    src.write_bytes(big_job())
    async with simulator(SimConfig(motion=False)) as sim:
        loop = asyncio.get_running_loop()
        tasks: list[asyncio.Task[None]] = []

        def progress(done_bytes: int, total: int | None) -> None:
            if done_bytes >= 2000 and not tasks:
                tasks.append(loop.create_task(sim.restart(silent_for=2.0)))

        async with client_for(sim, writes=True) as client:
            try:
                await client.upload(src, "UP.JBI", progress)
                f["upload"] = "completed (restart missed)"
            except TransferError as exc:
                f["upload"] = "outcome unknown" if exc.outcome_unknown else "failed, not stored"
            except NoAnswer as exc:
                f["upload"] = type(exc).__name__
            if tasks:
                await tasks[0]
            # After the controller is back, nothing may arrive or be stored behind our back.
            await client.read_status()
            f["stored"] = "UP.JBI" in sim.state.files
            f["loads"] = [x for x in sim.counters.files if x[0] == "load"]
    ok = bool(tasks) and f["upload"] == "failed, not stored" and not f["stored"] and not f["loads"]
    return Row("restart mid-upload", done,
               f"client: {f['upload']}; stored on controller: {f['stored']}; loads executed: "
               f"{len(f['loads'])} (never restarted by the client)", ok, f)


async def error_everything(folder: Path, scale: Scale) -> Row:
    done = "every request answered 0x1F + 0xCFFF; reads, writes, and the app"
    f: dict[str, Any] = {}
    faults = Faults()
    async with simulator(SimConfig(motion=False), faults) as sim:
        async with app_on(sim, folder) as run:
            faults.error_everything = 1.0
            t0 = time.monotonic()
            await run.until(lambda: "CFFF" in run.text() or "other error" in run.text(), 10.0,
                            "the error never shown")
            f["t_error_shown"] = time.monotonic() - t0
            await run.until(lambda: "STALE" in run.bar(), 10.0, "data never marked STALE")
            f["t_stale"] = time.monotonic() - t0
            async with client_for(sim, writes=True) as client:
                refused = 0
                for k in range(10):
                    for call in (client.read_status(), client.write_variable("D", 80, 4242 + k)):
                        try:
                            await call
                        except ControllerError:
                            refused += 1
                f["refused"] = refused
            f["writes applied"] = len(sim.counters.writes)
            faults.error_everything = 0.0
            t1 = time.monotonic()
            await run.until(lambda: "STALE" not in run.bar() and "CFFF" not in run.bar(), 10.0, "never recovered")
            f["t_recover"] = time.monotonic() - t1
    ok = f["refused"] == 20 and f["writes applied"] == 0
    return Row("errors only", done,
               f"app shows the error {f['t_error_shown']:.2f} s, STALE {f['t_stale']:.2f} s, clears "
               f"{f['t_recover']:.2f} s after; client: {f['refused']}/20 refused, writes applied "
               f"{f['writes applied']}", ok, f)


async def file_port_silent(folder: Path, scale: Scale) -> Row:
    done = "file port (10041) drops everything; robot port answers"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False), Faults(file_port_silent=True)) as sim:
        async with client_for(sim) as client:
            t0 = time.monotonic()
            try:
                await client.list_files("*.JBI")
                f["list"] = "answered?!"
            except Unreachable:
                f["list"] = "Unreachable"
            f["t_list"] = time.monotonic() - t0
            dest = folder / "dl"
            dest.mkdir(parents=True, exist_ok=True)
            try:
                await client.download("MASTER.JBI", dest)
                f["download"] = "answered?!"
            except (Unreachable, TransferError):
                f["download"] = "failed"
            f["files left"] = files_in(dest)
            f["status read"] = (await client.read_status()) is not None
        f["app online"] = "not checked (quick run)"
        if scale.slow_app_checks:  # the app's file timeout is 2 s, three attempts
            async with app_on(sim, folder / "app") as run:
                await run.show("files")
                await run.until(lambda: "no answer" in run.text(), 10.0, "the files screen never said so")
                f["app online"] = "ONLINE" in run.bar() and "STALE" not in run.bar()
    ok = (f["list"] == "Unreachable" and f["download"] == "failed" and not f["files left"]
          and f["status read"] and (f["app online"] is True or not scale.slow_app_checks))
    return Row("file port silent", done,
               f"list: {f['list']} after {f['t_list']:.2f} s; download failed, files left "
               f"{len(f['files left'])}; robot port still read; app: ONLINE and Files says "
               f"'no answer': {f['app online']}", ok, f)


async def hostile_names(folder: Path, scale: Scale) -> Row:
    done = "file list with ../x, /etc/passwd, NUL, control characters, 300 characters, [bold] markup"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False, hostile_names=True)) as sim:
        sim.state.files.put("[red]X.JBI", b"/JOB\r\nNOP\r\nEND\r\n")  # markup that is a legal name
        async with client_for(sim) as client:
            listing = await client.list_files("*")
            f["shown"] = list(listing)
            f["refused"] = len(listing.refused)
            dest = folder / "dl"
            dest.mkdir(parents=True, exist_ok=True)
            for name in listing:
                await client.download(name, dest)
            f["files written"] = files_in(folder)
        async with app_on(sim, folder / "app") as run:
            await run.show("files")
            await run.until(lambda: "[red]X.JBI" in run.text(), 10.0, "the markup name not shown literally")
            text = run.text()
            f["app shows hostile"] = [h for h in ("../x", "/etc/passwd", "passwd", "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA")
                                      if h in text.split("download folder")[0]]
            notes = " ".join(run.notes())
            f["warning shown"] = "unsafe" in notes
    escaped = [p for p in f["files written"] if not p.startswith("dl/") or p.count("/") != 1]
    unsafe = [n for n in f["shown"] if len(n) > 36 or ".." in n or any(c in n for c in "/\\\x00")
              or any(ord(c) < 32 or ord(c) == 127 for c in n)]
    ok = (not unsafe and f["refused"] >= 6 and "[red]X.JBI" in f["shown"] and not escaped
          and not f["app shows hostile"] and f["warning shown"])
    return Row("hostile file names", done,
               f"client: {len(f['shown'])} safe names, {f['refused']} refused; downloads stayed in the "
               f"folder: {not escaped}; app shows '[red]X.JBI' literally, no hostile name, warns: "
               f"{f['warning shown']}", ok, f)


async def invalid_text(folder: Path, scale: Scale) -> Row:
    done = "alarm name and S006/S007 with invalid Shift-JIS bytes"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False, invalid_text=True)) as sim:
        async with client_for(sim) as client:
            alarms = await client.read_active_alarms()
            s6 = await client.read_variable("S", 6)
            s7 = await client.read_variable("S", 7)
            f["alarm name valid"] = [a.name.valid for a in alarms]
            f["S006"] = (str(s6), s6.valid)
            f["S007"] = (str(s7), s7.valid)
        async with app_on(sim, folder) as run:
            await run.show("alarms")
            await run.until(lambda: "1377" in run.text(), 10.0, "alarm not shown")
            await run.jump("variables", "S006")
            await run.until(lambda: "S006" in run.text() and "S007" in run.text(), 10.0, "S page not shown")
            f["app alive"] = run.app.is_running
    ok = (f["alarm name valid"] and not any(f["alarm name valid"]) and not f["S006"][1]
          and not f["S007"][1] and f["app alive"])
    return Row("invalid Shift-JIS", done,
               f"decoded with replacement, marked invalid (alarm {f['alarm name valid']}, S006 "
               f"{f['S006'][0]!r}); the app shows alarm 1377 and S006/S007 without a crash", ok, f)


SCENARIOS = [restart_mid_poll, restart_mid_download, restart_mid_upload, error_everything,
             file_port_silent, hostile_names, invalid_text, *fidelity.SCENARIOS,
             *transfers.SCENARIOS]


async def controller_rows(scale: Scale, folder: Path) -> list[Row]:
    return await run_scenarios(SCENARIOS, scale, folder)
