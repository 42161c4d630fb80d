"""Benchmark 12, the session's poll driver: CPU per controller per round at 10 Hz, the asyncio
poller (session/poller.py on the event loop) against the poll thread (session/poll_thread.py:
a worker thread per session with the blocking driver, one hand-over per round), N = 1 and 64
controllers in one process, the two drivers taking turns in the same run. (A pool of a few
threads shared by many sessions: bench/experiments/poll_pool.py.)

Each session reads what the Dashboard reads (status, the job, pulse and cartesian position,
torque and position error: bench 6's six requests) through ControllerSession itself, so the
session's own work (apply, ages, the log) is in both figures. The simulators (demo cells, axes
moving) run in their own process. The windows start once every session has detected its model
and done two rounds. Baseline of each thread row: the asyncio rows of the same N, same run.

    python -m bench.b12_poll_thread [--quick | --smoke]
"""

from __future__ import annotations

import asyncio
import statistics
import sys
import time
from typing import Any

from hses_tui.client import ClientConfig, HSESClient
from hses_tui.session import ControllerSession

from .common import LOOPBACK, Row, SimProcess, cpu_now

NAME = "12 poll driver"
INTERVAL = 0.1
DRIVERS = ("asyncio", "thread")


async def _positions(client):
    return (await client.read_position("R1", False), await client.read_position("R1", True))


async def _torque(client):
    return (await client.read_torque("R1"), await client.read_position_error("R1"))


async def window(addresses: list[tuple[int, int]], driver: str, seconds: float,
                 make_session: Any = None) -> dict:
    """One measuring window: N sessions polling at 10 Hz with ``driver`` (``make_session``:
    changes each session before it runs; bench/experiments/poll_pool.py)."""
    clients = [HSESClient(ClientConfig(LOOPBACK, robot_port=r, file_port=f, timeout=1.0))
               for r, f in addresses]
    sessions = []
    for i, client in enumerate(clients):
        await client.open()
        session = ControllerSession(f"c{i}", client, interval=INTERVAL, driver=driver)
        session.register("job", lambda c: c.read_job())
        session.register("positions", _positions)
        session.register("torque", _torque)
        if make_session is not None:
            make_session(session)
        sessions.append(session)
    tasks = []
    try:
        for i, session in enumerate(sessions):  # spread over the interval, as bench 6
            tasks.append(asyncio.create_task(session.run()))
            await asyncio.sleep(INTERVAL / len(sessions))  # staggering the starts, not synchronisation
        deadline = time.monotonic() + 60.0
        while not all(s.info is not None and s.poller.rounds >= 2 for s in sessions):
            if time.monotonic() > deadline:
                raise RuntimeError(f"{driver}: the sessions did not all answer within 60 s")
            await asyncio.sleep(0.05)  # waiting on the condition above, with a deadline
        rounds0 = sum(s.poller.rounds for s in sessions)
        timeouts0 = sum(s.poll_client.stats.timeouts for s in sessions)
        cpu0, t0 = cpu_now(), time.perf_counter()
        await asyncio.sleep(seconds)  # the measuring window
        wall, cpu = time.perf_counter() - t0, cpu_now() - cpu0
        rounds = sum(s.poller.rounds for s in sessions) - rounds0
        timeouts = sum(s.poll_client.stats.timeouts for s in sessions) - timeouts0
        stale = sum(s.stale("positions") for s in sessions)
    finally:
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        for client in clients:
            await client.close()
    n = len(sessions)
    return {"cpu_us_per_round": cpu / max(rounds, 1) * 1e6, "cpu_share_per_controller": cpu / wall / n,
            "rounds_per_s_per_controller": rounds / wall / n, "timeouts": timeouts, "stale": stale}


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    sizes = (1, 2) if smoke else (1, 64)
    seconds = 0.5 if smoke else 3.0 if quick else 6.0
    turns = 1 if smoke else 2 if quick else 3
    rows = []
    for n in sizes:
        results: dict[str, list[dict]] = {d: [] for d in DRIVERS}
        with SimProcess(count=n, demo=True, config={"motion": True}) as sim:
            for turn in range(turns):
                # Alternating, and the order flipped every turn: neither gets the warmer cache.
                for driver in (DRIVERS if turn % 2 == 0 else DRIVERS[::-1]):
                    results[driver].append(asyncio.run(window(sim.addresses, driver, seconds)))
        med = {d: {k: statistics.median(r[k] for r in results[d]) for k in results[d][0]} for d in DRIVERS}
        spread = {d: (min(r["cpu_us_per_round"] for r in results[d]), max(r["cpu_us_per_round"] for r in results[d]))
                  for d in DRIVERS}
        for driver in DRIVERS:
            m = med[driver]
            base = med["asyncio"]["cpu_us_per_round"] if driver != "asyncio" else None
            rows.append(Row(NAME, f"N = {n}, {driver} poller: CPU per controller per round", m["cpu_us_per_round"],
                            "µs", base, "asyncio poller" if base else "", "< asyncio" if base else "",
                            (m["cpu_us_per_round"] < base) if base else None,
                            {"min_max_us": spread[driver], "cpu_percent_per_controller": m["cpu_share_per_controller"] * 100,
                             "rounds_per_s_per_controller": m["rounds_per_s_per_controller"],
                             "timeouts": m["timeouts"], "stale_at_end": m["stale"], "turns": turns,
                             "seconds": seconds}))
    return rows


if __name__ == "__main__":
    from .common import machine
    from .run import details, table

    info = machine()
    print(f"Machine: {info['nproc']} CPUs, {info['cpu_model']}, Python {info['python']}; {info['date_utc']}")
    out = run(quick="--quick" in sys.argv, smoke="--smoke" in sys.argv)
    print(table(out) + "\n\n" + details(out))
