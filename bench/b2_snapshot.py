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

Issue 14 adds the peer and the blocking driver: yrcom 0.3.1's burst (``_tx_multi``, what its
``poll_all`` sends, here with the same six reads, decoded with its own decoders: its success path)
and our ``BlockingClient.gather``; and, against a simulator with no service time, the client CPU
of one snapshot (full speed, taking turns with a blocking socket loop sending the same six
datagrams as a burst). Goal: the blocking driver's CPU per snapshot <= yrcom's. In the CPU
measurement every contender's six requests are built once (yrcom's list, our operations).
"""

from __future__ import annotations

import asyncio
import socket
import statistics
import time

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient
from hses_tui.client.blocking import BlockingClient
from hses_tui.client.blocking import run as run_blocking

from . import goals
from .common import LOOPBACK, Deadline, Row, SimProcess, cpu_now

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


def blocking_burst(client: BlockingClient, ops: "list[P.Operation] | None" = None) -> int:
    # ``ops`` built once, as yrcom's request list is (both sides prebuilt: issue 14's fair
    # comparison); None: built anew, as a caller with new arguments would.
    if ops is None:
        ops = snapshot_ops()
    results = run_blocking(client.gather(ops))
    assert isinstance(results[0], P.Status)
    return len(ops)


def _yrcom_snapshot():
    """yrcom's burst of the same six reads, decoded with its own decoders; None without yrcom."""
    try:
        import yrcom
        from yrcom import hses_client as Y
    except ImportError:
        return None
    reqs = [(Y._CMD_STATUS, 1, 0, Y._SVC_GET_ALL, b""), (Y._CMD_JOB, 1, 0, Y._SVC_GET_ALL, b""),
            (Y._CMD_POSITION, 1, 0, Y._SVC_GET_ALL, b""), (Y._CMD_POSITION, 101, 0, Y._SVC_GET_ALL, b""),
            (Y._CMD_ALARM, 1, 0, Y._SVC_GET_ALL, b""), (Y._CMD_TORQUE, 1, 0, Y._SVC_GET_ALL, b"")]
    decoders = [Y._decode_status, Y._decode_job, Y._decode_position, Y._decode_position,
                Y._decode_alarm, lambda data: Y._decode_axis_int32(data, "torque")]

    def snapshot(client) -> int:
        answers = client._tx_multi(reqs)
        out = [decode(r.data) for decode, r in zip(decoders, answers) if r is not None and r.status == 0]
        assert len(out) == len(reqs) and "servo_on" in out[0]
        return len(reqs)
    return yrcom, snapshot


def blocking_loop_burst(port: int, snapshots: int) -> tuple[float, int]:
    """The floor: the six datagrams sent at once on a blocking socket, the six answers received
    and matched by id; no decoding."""
    datagrams = [bytearray(op.request(1).encode()) for op in snapshot_ops()]
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((LOOPBACK, 0))
    sock.settimeout(2.0)
    target = (LOOPBACK, port)
    rid = 0
    try:
        cpu0 = cpu_now()
        for _ in range(snapshots):
            want = set()
            for d in datagrams:
                rid = rid % 255 + 1
                d[11] = rid
                want.add(rid)
                sock.sendto(d, target)
            while want:
                answer = sock.recv(512)
                want.discard(answer[11])
        return cpu_now() - cpu0, snapshots
    finally:
        sock.close()


def snapshot_cpu(port: int, file_port: int, snapshots: int, rounds: int) -> dict[str, list[float]]:
    """CPU microseconds per snapshot at full speed (no service time), the contenders in turns."""
    out: dict[str, list[float]] = {"loop": [], "blocking": [], "asyncio": [], "yrcom": []}
    peer = _yrcom_snapshot()
    config = ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=2.0,
                          max_in_flight=8, id_reuse_age=0.0)

    ops = snapshot_ops()  # every contender's six requests built once (yrcom's list is too)

    async def asyncio_round() -> float:
        client = HSESClient(config)
        async with client:
            await client.gather(ops)
            cpu0 = cpu_now()
            for _ in range(snapshots):
                await client.gather(ops)
            return cpu_now() - cpu0

    def blocking_round() -> None:
        with BlockingClient(config) as client:
            blocking_burst(client, ops)
            cpu0 = cpu_now()
            for _ in range(snapshots):
                blocking_burst(client, ops)
            out["blocking"].append((cpu_now() - cpu0) / snapshots * 1e6)

    def peer_round() -> None:
        yrcom, snapshot = peer
        with yrcom.HsesClient(LOOPBACK, port=port, timeout=2.0) as client:
            snapshot(client)
            cpu0 = cpu_now()
            for _ in range(snapshots):
                snapshot(client)
            out["yrcom"].append((cpu_now() - cpu0) / snapshots * 1e6)

    for n in range(rounds):
        cpu, count = blocking_loop_burst(port, snapshots)
        out["loop"].append(cpu / count * 1e6)
        # The goal's pair back to back, the one that goes first turning every round.
        pair = [blocking_round] + ([peer_round] if peer is not None else [])
        for measure in (pair if n % 2 == 0 else pair[::-1]):
            measure()
        out["asyncio"].append(asyncio.run(asyncio_round()) / snapshots * 1e6)
    return out


def measure_peer(port: int, rounds: int, seconds: float) -> float | None:
    peer = _yrcom_snapshot()
    if peer is None:
        return None
    yrcom, snapshot = peer
    with yrcom.HsesClient(LOOPBACK, port=port, timeout=2.0) as client:
        snapshot(client)
        deadline = Deadline(seconds)
        done = 0
        t0 = time.perf_counter()
        while done < rounds and deadline:
            snapshot(client)
            done += 1
        return (time.perf_counter() - t0) / done


def measure_blocking(port: int, file_port: int, rounds: int, seconds: float) -> float:
    config = ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=2.0, max_in_flight=8)
    with BlockingClient(config) as client:
        blocking_burst(client)
        deadline = Deadline(seconds)
        done = 0
        t0 = time.perf_counter()
        while done < rounds and deadline:
            blocking_burst(client)
            done += 1
        return (time.perf_counter() - t0) / done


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
            blk = measure_blocking(port, file_port, rounds, seconds)
            peer = measure_peer(port, rounds, seconds)
        service = SERVICE_MS / 1000
        rows.append(Row(NAME, f"{model}: blocking driver burst", blk * 1000, "ms/snapshot",
                        None if peer is None else peer * 1000, "yrcom 0.3.1 burst", goals.SNAPSHOT_PACED.text,
                        None if peer is None else goals.SNAPSHOT_PACED.met(blk / peer),
                        {"service_times": blk / service, "asyncio_burst_ms": bur * 1000}))
        for case, value, n in (("sequential (1 in flight)", seq, n_seq), ("burst (8 in flight)", bur, n_bur),
                               ("fewest requests + burst", few, n_few)):
            goal = "< 2 service times" if case.startswith("burst") and "serial" not in model else ""
            met = (value < 2 * service) if goal else None
            rows.append(Row(NAME, f"{model}: {case}", value * 1000, "ms/snapshot", seq * 1000,
                            "sequential", goal, met,
                            {"service_times": value / service, "requests": n,
                             "snapshots_per_s": 1 / value}))
    with SimProcess(config={"demo": True, "motion": True}) as sim:
        port, file_port = sim.addresses[0]
        # Many short rounds, the goal's figure the median of the same round's ratios (as bench 1).
        cpu = snapshot_cpu(port, file_port, 30 if smoke else 150 if quick else 500,
                           1 if smoke else 5 if quick else 15)
    med = {k: statistics.median(v) for k, v in cpu.items() if v}
    spread = {k: f"{min(v):.0f}-{max(v):.0f}" for k, v in cpu.items() if v}
    if "yrcom" in med:
        ratios = [ours / peer for ours, peer in zip(cpu["blocking"], cpu["yrcom"])]
        ratio = statistics.median(ratios)
        rows.append(Row(NAME, "full speed: blocking driver CPU per snapshot", ratio * med["yrcom"],
                        "us", med["yrcom"], "yrcom 0.3.1 burst", goals.SNAPSHOT_CPU.text,
                        goals.SNAPSHOT_CPU.met(ratio),
                        {"range_us": spread["blocking"], "yrcom_range_us": spread["yrcom"],
                         "loop_us": med["loop"], "median_us": med["blocking"],
                         "ratio": "median of the per-round ratios "
                                  f"{min(ratios):.2f}-{max(ratios):.2f}x (the figure is yrcom's "
                                  "median times it)"}))
        rows.append(Row(NAME, "full speed: asyncio client CPU per snapshot", med["asyncio"], "us",
                        med["yrcom"], "yrcom 0.3.1 burst", extra={"range_us": spread["asyncio"]}))
    rows.append(Row(NAME, "full speed: blocking driver CPU per snapshot, against the floor",
                    med["blocking"], "us", med["loop"], "blocking socket loop, same burst",
                    extra={"range_us": spread["blocking"], "loop_range_us": spread["loop"]}))
    return rows
