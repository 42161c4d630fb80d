"""Soak (issue 5): the app at 10 Hz against a simulator with 10 % loss and periodic restarts.

Watches, every ``sample_every`` seconds: resident memory, live Python objects, the app's message
queue, the client's request ids in flight / held after a timeout (``quarantined``) / its local
ports (``recent``), file sessions held by the simulator, asyncio tasks, app workers, log lines kept. Every ``download_every`` seconds the
operator downloads a file (it must finish, one way or the other, within a deadline: no stuck
transfer). At the end the datagram counters of both sides must add up.
"""

from __future__ import annotations

import asyncio
import gc
import os
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hses_tui.sim import Faults, SimConfig

from .common import app_on, simulator, wait_until


def rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


@dataclass
class Sample:
    t: float
    rss_mb: float
    objects: int
    message_queue: int
    in_flight: int
    quarantined: int
    recent: int
    sim_sessions: int
    tasks: int
    workers: int
    events: int
    rounds: int
    link: str


@dataclass
class SoakResult:
    seconds: float
    samples: list[Sample] = field(default_factory=list)
    restarts: int = 0
    downloads: int = 0
    downloads_ok: int = 0
    downloads_failed: int = 0
    stuck: int = 0
    counters: dict[str, Any] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)

    def growth(self, attr: str) -> float:
        """Median of the last quarter minus median of the second quarter (after warm-up)."""
        values = [getattr(s, attr) for s in self.samples]
        if len(values) < 8:
            return float("nan")
        q = len(values) // 4
        return statistics.median(values[-q:]) - statistics.median(values[q:2 * q])


async def soak(duration: float, folder: Path, loss: float = 0.10, restart_every: float = 120.0,
               restart_for: float = 3.0, sample_every: float = 15.0, download_every: float = 45.0,
               progress: Any = None) -> SoakResult:
    result = SoakResult(duration)
    faults = Faults(loss=loss, seed=42)
    from hses_tui.tui.app import PANELS

    async with simulator(SimConfig.demo_preset(file_block_size=479), faults) as sim:
        sim.state.files.put("SOAK.JBI", b"/JOB\r\n//NAME SOAK\r\nNOP\r\n" + b"MOVJ VJ=10.0\r\n" * 600 + b"END\r\n")
        async with app_on(sim, folder, wait_status=False, record=False) as run:
            app = run.app
            await run.until(lambda: app.poller is not None, 20.0, "no poller")
            start = time.monotonic()
            next_sample = start
            next_restart = start + restart_every
            next_download = start + download_every / 3
            next_screen = start + (10.0 if os.environ.get("SOAK_SWITCH", "1") == "1" else 1e9)
            screen = 0
            restart_task: asyncio.Task[None] | None = None
            while time.monotonic() - start < duration:
                now = time.monotonic()
                if now >= next_sample:
                    next_sample += sample_every
                    client = app.client
                    channel = client._robot if client is not None else None
                    s = Sample(round(now - start, 1), rss_mb(), len(gc.get_objects()),
                               app._message_queue.qsize() if hasattr(app, "_message_queue") else -1,
                               len(channel._in_flight) if channel else -1,
                               sum(len(p.book.timed_out_ids()) for p in channel.ports) if channel else -1,
                               len(channel.ports) if channel else -1,
                               len(sim.sim.files.sessions), len(asyncio.all_tasks()), len(list(app.workers)),
                               len(app.events), app.poller.rounds if app.poller else 0,
                               str(client.link) if client else "-")
                    result.samples.append(s)
                    if progress:
                        progress(s)
                if now >= next_restart and (restart_task is None or restart_task.done()):
                    next_restart += restart_every
                    result.restarts += 1
                    restart_task = asyncio.get_running_loop().create_task(
                        sim.restart(silent_for=restart_for, power_cycle=False))
                if now >= next_screen and not app._busy:
                    next_screen += 10.0
                    screen = (screen + 1) % 4
                    app.action_show(PANELS[(0, 1, 3, 2)[screen]].SCREEN_ID)
                if now >= next_download and not app._busy:
                    next_download += download_every
                    result.downloads += 1
                    target = app.download_dir / "SOAK.JBI"
                    if target.exists():
                        target.unlink()
                    app.download_file("SOAK.JBI")
                    try:
                        # 4 attempts x 2 s file timeout x a few blocks, generously bounded.
                        await run.until(lambda: not app._busy, 90.0, "download stuck")
                    except AssertionError:
                        result.stuck += 1
                        result.problems.append(f"download stuck at {now - start:.0f} s")
                    if target.exists():
                        result.downloads_ok += 1
                        if target.read_bytes() != sim.state.files.get("SOAK.JBI"):
                            result.problems.append("downloaded bytes differ")
                    else:
                        result.downloads_failed += 1
                    leftovers = [p.name for p in app.download_dir.iterdir() if p.name != "SOAK.JBI"]
                    if leftovers:
                        result.problems.append(f"partial files: {leftovers}")
                await run.until(lambda: True)  # let the app run one refresh
                await asyncio.sleep(0.05)  # the soak's own pace (not synchronisation)
            if restart_task is not None:
                await restart_task
            # Recovery at the end: fresh status again.
            faults.loss = 0.0
            await run.until(lambda: "ONLINE" in run.bar() and "STALE" not in run.bar(), 30.0, "no recovery at the end")
            await wait_until(lambda: not app._busy, 30.0)
            client = app.client
            app.poller.pause(True)  # let the round in progress finish, then count
            await run.until(lambda: not client._robot._in_flight and not client._file._in_flight, 10.0,
                            "exchanges stuck in flight")
            stats = client.stats
            sent_side = sim.counters.received + faults.stats["lost_request"] + faults.stats["silent_drop"]
            result.counters = {
                "client sent": stats.sent, "simulator received + dropped by the fault": sent_side,
                "simulator answered": sim.counters.answered, "answers lost by the fault": faults.stats["lost_answer"],
                "client answered": stats.answered, "client timeouts": stats.timeouts, "client retries": stats.retries,
                "discarded late": stats.discarded_late, "discarded duplicate": stats.discarded_duplicate,
                "discarded foreign": stats.discarded_foreign, "discarded malformed": stats.discarded_malformed,
                "poll rounds": app.poller.rounds if app.poller else 0,
                "writes applied": len(sim.counters.writes),
            }
            in_flight_now = len(client._robot._in_flight) + len(client._file._in_flight)
            # Every datagram the client sent was received by the simulator or dropped by the
            # injected loss / the restart's silence (nothing else loses datagrams on loopback).
            if stats.sent != sent_side:
                result.problems.append(f"sent {stats.sent} != received+dropped {sent_side}")
            # Every answer the simulator sent reached the client, except those the fault dropped;
            # the client accounted each one (answered or discarded).
            got = stats.answered + stats.discarded
            if sim.counters.answered - faults.stats["lost_answer"] != got:
                result.problems.append(f"answers sent {sim.counters.answered} - lost {faults.stats['lost_answer']}"
                                       f" != accounted by the client {got}")
            if in_flight_now:
                result.problems.append(f"{in_flight_now} exchanges still in flight at the end")
            if sim.counters.writes:
                result.problems.append("a read-only app wrote something")
    result.seconds = time.monotonic() - start
    return result
