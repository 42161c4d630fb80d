"""File-transfer faults (issue 9, item 2): a controller that never sends the last block of a
download or of a file list, data blocks of an upload that the network repeats late, and a whole
backup at 30 % loss. Client only; the figures go to docs/RELIABILITY.md.

``RepeatingProxy`` stands between the client and the simulator's file port and sends some of the
client's upload data blocks a second time, 5-50 ms later: by then the controller has ACKed the
block and the client has sent the next one (what a Wi-Fi bridge or a VPN may do).
"""

from __future__ import annotations

import asyncio
import hashlib
import os
import random
import time
import tracemalloc
from pathlib import Path
from typing import Any

from hses_tui.client import (RepeatedBlockRefused, TransferError, TransferTooLarge,
                             Unreachable)
from hses_tui.sim import Faults, RunningSimulator, SimConfig

from .common import LOOPBACK, Row, Scale, client_for, run_scenarios, simulator

LOAD = 0x15


class _Side(asyncio.DatagramProtocol):
    def __init__(self, on_datagram) -> None:
        self.on_datagram = on_datagram
        self.transport: asyncio.DatagramTransport | None = None

    def connection_made(self, transport) -> None:
        self.transport = transport

    def datagram_received(self, data: bytes, addr: Any) -> None:
        self.on_datagram(data, addr)


class RepeatingProxy:
    """A UDP relay for one client in front of ``target``; with probability ``repeat`` a client
    upload data block (ACK byte 1, block number > 0, service 0x15) is sent again after
    ``delay_ms`` (uniform). ``repeated`` counts the copies sent."""

    def __init__(self, target: tuple[str, int], repeat: float, delay_ms: tuple[float, float] = (5, 50),
                 seed: int = 1) -> None:
        self.target = target
        self.repeat = repeat
        self.delay_ms = delay_ms
        self.rng = random.Random(seed)
        self.repeated = 0
        self.client: Any = None
        self._front: _Side | None = None
        self._back: _Side | None = None

    async def start(self) -> "RepeatingProxy":
        loop = asyncio.get_running_loop()
        _, self._front = await loop.create_datagram_endpoint(lambda: _Side(self._from_client),
                                                             local_addr=(LOOPBACK, 0))
        _, self._back = await loop.create_datagram_endpoint(lambda: _Side(self._from_target),
                                                            local_addr=(LOOPBACK, 0))
        return self

    @property
    def address(self) -> tuple[str, int]:
        assert self._front and self._front.transport
        return self._front.transport.get_extra_info("sockname")[:2]

    @staticmethod
    def is_upload_block(data: bytes) -> bool:
        return (len(data) >= 32 and data[:4] == b"YERC" and data[10] == 1
                and int.from_bytes(data[12:16], "little") != 0 and data[29] == LOAD)

    def _from_client(self, data: bytes, addr: Any) -> None:
        self.client = addr
        back = self._back.transport if self._back else None
        if back is None or back.is_closing():
            return
        back.sendto(data, self.target)
        if self.is_upload_block(data) and self.rng.random() < self.repeat:
            delay = self.rng.uniform(*self.delay_ms) / 1000
            asyncio.get_running_loop().call_later(delay, self._repeat, data)

    def _repeat(self, data: bytes) -> None:
        back = self._back.transport if self._back else None
        if back is not None and not back.is_closing():
            self.repeated += 1
            back.sendto(data, self.target)

    def _from_target(self, data: bytes, addr: Any) -> None:
        front = self._front.transport if self._front else None
        if front is not None and not front.is_closing() and self.client is not None:
            front.sendto(data, self.client)

    def close(self) -> None:
        for side in (self._front, self._back):
            if side is not None and side.transport is not None:
                side.transport.close()


def job_of(size: int) -> bytes:
    """A loadable job (/JOB, NOP, END) of about ``size`` bytes."""
    lines = [b"/JOB", b"//NAME UP", b"NOP"]
    n = 0
    while sum(len(x) + 2 for x in lines) < size:
        lines.append(b"MOVJ C%05d VJ=10.00" % n)
        n += 1
    return b"\r\n".join(lines + [b"END"]) + b"\r\n"


def _rss_mib() -> float:
    """This process's resident memory now (Linux), in MiB; 0 where /proc is missing."""
    try:
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


def _peak_rss_mib() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def blocks_sent(sim: RunningSimulator) -> int:
    return sim.counters.received  # lock-step: one block out per datagram in


async def endless_download(folder: Path, scale: Scale) -> Row:
    cap = 1024 * 1024
    done = (f"a save that never sends its last block; max_download_size {cap} B (default 64 MiB); "
            "memory traced")
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False, endless_download=True)) as sim:
        async with client_for(sim, max_download_size=cap) as client:
            tracemalloc.start()
            t0 = time.monotonic()
            try:
                await asyncio.wait_for(client.download("MASTER.JBI", folder), 120)
                f["outcome"] = "completed?!"
            except TransferTooLarge:
                f["outcome"] = "TransferTooLarge"
            except (TransferError, Unreachable, asyncio.TimeoutError) as exc:
                f["outcome"] = type(exc).__name__
            f["t"] = time.monotonic() - t0
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
            f["peak MiB"] = peak / 2**20
            f["requests seen by the controller"] = blocks_sent(sim)
            f["files left"] = sorted(p.name for p in folder.iterdir())
            f["read after"] = (await client.read_status()) is not None
        default = ""
        if scale.slow_app_checks:  # the full run: the default 64 MiB limit, RSS before and after
            async with client_for(sim) as client:
                before, peak_before = _rss_mib(), _peak_rss_mib()
                t0 = time.monotonic()
                try:
                    await asyncio.wait_for(client.download("MASTER.JBI", folder), 600)
                    f["default limit"] = "completed?!"
                except TransferTooLarge:
                    f["default limit"] = "TransferTooLarge"
                except (TransferError, Unreachable, asyncio.TimeoutError) as exc:
                    f["default limit"] = type(exc).__name__
                f["default t"] = time.monotonic() - t0
                f["RSS growth MiB"] = _rss_mib() - before
                f["peak RSS growth MiB"] = _peak_rss_mib() - peak_before
                f["files left (default)"] = sorted(p.name for p in folder.iterdir())
            default = (f"; with the default 64 MiB limit: {f['default limit']} after "
                       f"{f['default t']:.0f} s, peak RSS {f['peak RSS growth MiB']:+.0f} MiB")
    ok = (f["outcome"] == "TransferTooLarge" and not f["files left"] and f["read after"]
          and f["peak MiB"] < 4 * cap / 2**20
          and f.get("default limit", "TransferTooLarge") == "TransferTooLarge"
          and not f.get("files left (default)"))
    return Row("endless download", done,
               f"{f['outcome']} after {f['t']:.1f} s and {f['requests seen by the controller']} "
               f"datagrams; traced peak {f['peak MiB']:.1f} MiB; files left {len(f['files left'])}; "
               f"a read afterwards: {f['read after']}{default}", ok, f)


async def endless_list(folder: Path, scale: Scale) -> Row:
    cap = 256 * 1024
    done = f"a file list that never ends; max_list_size {cap} B (default 4 MiB)"
    f: dict[str, Any] = {}
    async with simulator(SimConfig(motion=False, endless_list=True)) as sim:
        async with client_for(sim, max_list_size=cap) as client:
            t0 = time.monotonic()
            try:
                await asyncio.wait_for(client.list_files("*.*"), 120)
                f["outcome"] = "completed?!"
            except TransferTooLarge:
                f["outcome"] = "TransferTooLarge"
            except (TransferError, Unreachable, asyncio.TimeoutError) as exc:
                f["outcome"] = type(exc).__name__
            f["t"] = time.monotonic() - t0
            f["datagrams"] = blocks_sent(sim)
            sim.sim.config = sim.sim.config.with_(endless_list=False)  # the controller recovers
            f["list after"] = len(await client.list_files("*.JBI"))
    ok = f["outcome"] == "TransferTooLarge" and f["list after"] > 0
    return Row("endless file list", done,
               f"{f['outcome']} after {f['t']:.1f} s and {f['datagrams']} datagrams; the next "
               f"list works ({f['list after']} jobs)", ok, f)


async def late_repeated_blocks(folder: Path, scale: Scale) -> Row:
    size = 48_000 if scale.slow_app_checks else 20_000
    uploads = 10 if scale.slow_app_checks else 3
    done = (f"{uploads} uploads of a {size // 1000} kB job; 30 % of data blocks repeated 5-50 ms "
            "late by the network; 10 ms service; simulator default and strict (E4A1)")
    f: dict[str, Any] = {"stored": 0, "strict refused": 0, "strict other": []}
    data = job_of(size)
    src = folder / "UP.JBI"
    src.write_bytes(data)
    for mode in ("ignore", "strict"):
        # 10 ms per request, a controller's pace: a copy 5-50 ms late lands mid-upload.
        async with simulator(SimConfig(motion=False, repeated_block=mode), Faults(service_ms=10)) as sim:
            proxy = await RepeatingProxy(sim.file_address, 0.3).start()
            try:
                async with client_for(sim, writes=True, file_port=proxy.address[1]) as client:
                    for n in range(uploads):
                        name = f"UP{n}.JBI"
                        try:
                            await client.upload(src, name)
                        except RepeatedBlockRefused:
                            f["strict refused"] += mode == "strict"
                            continue
                        except TransferError as exc:
                            f["strict other" if mode == "strict" else "failed"] = str(exc)
                            continue
                        if mode == "ignore" and sim.state.files.get(name) == data:
                            f["stored"] += 1
                f[f"repeats ({mode})"] = proxy.repeated
            finally:
                proxy.close()
    ok = f["stored"] == uploads and f["strict refused"] == uploads and f["repeats (ignore)"] > 0
    return Row("late repeated upload blocks", done,
               f"default: {f['stored']}/{uploads} stored intact ({f['repeats (ignore)']} copies "
               f"of data blocks sent 5-50 ms late); strict: {f['strict refused']}/{uploads} refused with "
               "'the controller refused a repeated block'", ok, f)


async def backup_at_loss(folder: Path, scale: Scale) -> Row:
    """The CLI's backup, through main(), against a simulator on its own thread at 30 % loss."""
    import json
    import threading

    from hses_tui.cli import main
    from hses_tui.sim import Simulator, serve

    files = 20 if scale.slow_app_checks else 6
    done = (f"'backup' of {files} jobs of 2-12 kB at 30 % loss both ways, --block-retries 30 "
            "--retries 10 --file-timeout 0.05")
    loop = asyncio.new_event_loop()
    thread = threading.Thread(target=loop.run_forever, daemon=True)
    thread.start()
    f: dict[str, Any] = {}
    try:
        sim = Simulator(SimConfig(motion=False))
        sim.state.files.clear()
        rng = random.Random(3)
        for n in range(files):
            sim.state.files.put(f"J{n:03d}.JBI", job_of(rng.randrange(2_000, 12_000)))
        running = asyncio.run_coroutine_threadsafe(
            serve(sim, LOOPBACK, 0, 0, Faults(loss=0.3, seed=5)), loop).result(10)
        out = folder / "backup"
        argv = ["backup", str(out), "--host", LOOPBACK, "--port", str(running.robot_address[1]),
                "--file-port", str(running.file_address[1]), "--timeout", "0.05",
                "--file-timeout", "0.05", "--retries", "10", "--block-retries", "30"]
        t0 = time.monotonic()
        code = await asyncio.to_thread(main, argv)
        f["t"] = time.monotonic() - t0
        f["exit"] = code
        manifest = json.loads((out / "MANIFEST.json").read_text("utf-8"))
        f["saved"] = len(manifest["files"])
        f["intact"] = sum(hashlib.sha256((out / e["name"]).read_bytes()).hexdigest() == e["sha256"]
                          and (out / e["name"]).read_bytes() == sim.state.files.get(e["name"])
                          for e in manifest["files"])
        f["failed"] = len(manifest["failed"])
        f["lost"] = running.faults.stats["lost_request"] + running.faults.stats["lost_answer"]
        asyncio.run_coroutine_threadsafe(running.close(), loop).result(10)
    finally:
        loop.call_soon_threadsafe(loop.stop)
        thread.join(10)
        loop.close()
    ok = f["exit"] == 0 and f["saved"] == files and f["intact"] == files
    return Row("backup at 30 % loss", done,
               f"exit {f['exit']}: {f['saved']}/{files} saved, {f['intact']} identical to the "
               f"controller's, {f['failed']} failed; {f['lost']} datagrams lost; {f['t']:.1f} s",
               ok, f)


SCENARIOS = [endless_download, endless_list, late_repeated_blocks, backup_at_loss]


async def transfer_rows(scale: Scale, folder: Path) -> list[Row]:
    return await run_scenarios(SCENARIOS, scale, folder)
