"""Benchmark 6, scale: one process polling N simulated controllers at 10 Hz (N = 1, 8, 32, 128).

Each controller gets the dashboard's reads (status, job, pulse and cartesian position, torque,
position error) every 100 ms, one request in flight per controller, all controllers in one event
loop. The simulators run in a separate process. Goal: CPU per controller stays flat as N grows
(the baseline of each row is N = 1, measured in the same run).
"""

from __future__ import annotations

import asyncio
import time

from hses_tui.client import ClientConfig, HSESClient

from .common import LOOPBACK, Row, SimProcess, cpu_now

NAME = "6 scale"
INTERVAL = 0.1


async def poll(client: HSESClient, offset: float, until: float, counts: list[int], index: int) -> None:
    loop = asyncio.get_running_loop()
    next_round = loop.time() + offset
    while True:
        delay = next_round - loop.time()
        if delay > 0:
            await asyncio.sleep(delay)  # pacing of the 10 Hz poll, not synchronisation
        if loop.time() >= until:
            return
        await client.read_status()
        await client.read_job()
        await client.read_position("R1", False)
        await client.read_position("R1", True)
        await client.read_torque("R1")
        await client.read_position_error("R1")
        counts[index] += 1
        next_round = max(next_round + INTERVAL, loop.time())


async def measure(addresses: list[tuple[int, int]], seconds: float) -> dict:
    clients = [HSESClient(ClientConfig(LOOPBACK, robot_port=r, file_port=f, timeout=1.0)) for r, f in addresses]
    for client in clients:
        await client.open()
    try:
        for client in clients:  # warm-up: one round each
            await client.read_status()
        n = len(clients)
        counts = [0] * n
        loop = asyncio.get_running_loop()
        cpu0, t0 = cpu_now(), time.perf_counter()
        until = loop.time() + seconds
        await asyncio.gather(*(poll(c, INTERVAL * i / n, until, counts, i) for i, c in enumerate(clients)))
        wall, cpu = time.perf_counter() - t0, cpu_now() - cpu0
        timeouts = sum(c.stats.timeouts for c in clients)
        return {"cpu_share_per_controller": cpu / wall / n, "rounds_per_s_per_controller": sum(counts) / wall / n,
                "cpu_us_per_round": cpu / max(sum(counts), 1) * 1e6, "timeouts": timeouts}
    finally:
        for client in clients:
            await client.close()


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    sizes = (1, 2) if smoke else (1, 8, 32) if quick else (1, 8, 32, 128)
    seconds = 0.5 if smoke else 2.0 if quick else 10.0
    results = {}
    for n in sizes:
        with SimProcess(count=n, demo=True, config={"motion": True}) as sim:
            sim_cpu0 = sim.cpu_seconds()
            results[n] = asyncio.run(measure(sim.addresses, seconds))
            results[n]["sim_cpu_share"] = (sim.cpu_seconds() - sim_cpu0) / seconds
    base = results[sizes[0]]["cpu_share_per_controller"] * 100
    rows = []
    for n in sizes:
        r = results[n]
        value = r["cpu_share_per_controller"] * 100
        rows.append(Row(NAME, f"N = {n}: CPU per controller", value, "% core", base, "N = 1",
                        "flat (<= 1.5x)", value <= 1.5 * base,
                        {"rounds_per_s_per_controller": r["rounds_per_s_per_controller"],
                         "cpu_us_per_round": r["cpu_us_per_round"],
                         "timeouts": r["timeouts"], "simulator_cpu_share": r["sim_cpu_share"]}))
    return rows
