"""Benchmark 2, snapshot rate: one dashboard snapshot (status, job, pulse and cartesian position,
active alarms, torque) against a simulator that takes 15 ms per request.

Three ways: strictly one request in flight (the safe default), a burst (max_in_flight > 1, every
read of the snapshot sent at once, ``client.gather``), and the fewest requests (plural commands
where they apply). PROTOCOL.md §6 has plural commands for variables only, none for status, job,
positions, alarms or torque; what can still be saved is the alarm read, which the status bits
make unnecessary when neither ALARM nor ERROR is on.

Two service models of the simulator are measured: the default, where each request is executed
``service_ms`` after it arrives and the waits overlap (what yrcom's bursts suggest), and
``service_serial``, one request at a time, as PROTOCOL.md §10 reads ("only one command is
processed at a time"); there a burst cannot beat n service times and only fewer requests help.
"""

from __future__ import annotations

import asyncio
import time

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient

from .common import LOOPBACK, Deadline, Row, SimProcess

NAME = "2 snapshot"
SERVICE_MS = 15.0


def snapshot_ops() -> list[P.Operation]:
    """The six reads of one dashboard snapshot (active alarms = slot 1; more only if it is set)."""
    return [P.read_status(), P.read_job(), P.read_position("R1", False), P.read_position("R1", True),
            P.read_alarm(1), P.read_torque("R1")]


async def sequential(client: HSESClient) -> int:
    for op in snapshot_ops():
        await client.execute(op)
    return len(snapshot_ops())


async def burst(client: HSESClient) -> int:
    ops = snapshot_ops()
    results = await client.gather(ops)
    assert isinstance(results[0], P.Status)
    return len(ops)


async def fewest(client: HSESClient) -> int:
    """Status first; the alarm read only when the status says there is one; the rest in a burst."""
    status = await client.read_status()
    ops = snapshot_ops()[1:]
    if not (status.alarm or status.error):
        ops = [op for op in ops if op.command != 0x70]
    await client.gather(ops)
    return 1 + len(ops)


async def measure(port: int, file_port: int, way, in_flight: int, rounds: int, seconds: float) -> tuple[float, int]:
    client = HSESClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=2.0,
                                     max_in_flight=in_flight))
    async with client:
        await way(client)  # warm-up
        deadline = Deadline(seconds)
        done = requests = 0
        t0 = time.perf_counter()
        while done < rounds and deadline:
            requests += await way(client)
            done += 1
        return (time.perf_counter() - t0) / done, requests // done


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    rounds = 1 if smoke else 5 if quick else 40
    seconds = 3.0 if quick else 15.0
    rows: list[Row] = []
    models = (("15 ms overlapping", {"service_ms": SERVICE_MS}),
              ("15 ms serial (§10)", {"service_ms": SERVICE_MS, "service_serial": True}))
    for model, faults in models:
        with SimProcess(config={"demo": True, "motion": True}, faults=faults) as sim:
            port, file_port = sim.addresses[0]
            seq, n_seq = asyncio.run(measure(port, file_port, sequential, 1, rounds, seconds))
            bur, n_bur = asyncio.run(measure(port, file_port, burst, 8, rounds, seconds))
            few, n_few = asyncio.run(measure(port, file_port, fewest, 8, rounds, seconds))
        service = SERVICE_MS / 1000
        for case, value, n in (("sequential (1 in flight)", seq, n_seq), ("burst (8 in flight)", bur, n_bur),
                               ("fewest requests + burst", few, n_few)):
            goal = "< 2 service times" if case.startswith("burst") and "serial" not in model else ""
            met = (value < 2 * service) if goal else None
            rows.append(Row(NAME, f"{model}: {case}", value * 1000, "ms/snapshot", seq * 1000,
                            "sequential", goal, met,
                            {"service_times": value / service, "requests": n,
                             "snapshots_per_s": 1 / value}))
    return rows
