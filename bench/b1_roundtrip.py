"""Benchmark 1, round trip: our client's read_status() against a minimal blocking-socket loop.

Two more references show what asyncio itself costs: a bare DatagramProtocol loop (two passes of
the event loop per answer: one to read it, one to resume the task), and the least any asyncio
loop can do (one pass: the reader callback resumes the task, as our client's does).

Both send the same 0x72 datagram, one at a time, to the same simulator (a separate process), so
the CPU measured here is the client's alone. Goal: client CPU per request within 1.5x of the loop.
The pairs are like for like: the client at full speed (id_reuse_age=0) beside the loop at full
speed, and the client as configured by default (at most 255 requests per 0.1 s, idle between
bursts) beside the loop paced the same way. Idle gaps alone change what a request costs.

Issue 14 adds the peer and the blocking driver: yrcom 0.3.1 (``pip install .[bench]``;
``read_status()``, its success path only: it reads the answer status at the wrong offset,
PROTOCOL.md §1.2) and our ``BlockingClient`` (hses_tui/client/blocking.py: the same client rules on
a blocking socket). Goal: the blocking driver's CPU per request <= yrcom's, both at full speed.
"""

from __future__ import annotations

import asyncio
import socket
import statistics
import time

from hses_tui.client import ClientConfig, HSESClient
from hses_tui.client.blocking import BlockingClient
from hses_tui.client.blocking import run as run_blocking
from hses_tui.client.waiter import Waiter
from hses_tui.protocol import read_status

from . import goals
from .codec import codec_costs
from .common import LOOPBACK, Deadline, Row, SimProcess, cpu_now, user_now

NAME = "1 round trip"
PACE_S = 0.1  # the client's default id_reuse_age: 255 ids per 0.1 s


def blocking_loop(port: int, count: int, seconds: float,
                  paced: bool = False) -> tuple[int, float, float, float]:
    """The baseline: sendto / recvfrom on a blocking socket, request id patched, answer id checked.

    ``paced``: at most 255 requests per 0.1 s, idle in between, the pattern our client's
    ``id_reuse_age`` gives it at full speed. Idle gaps change the CPU a request costs (here about
    half: the two processes then tend to share a core), so a paced client is compared with a
    paced loop, and a client at full speed with a loop at full speed."""
    template = bytearray(read_status().request(1).encode())
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((LOOPBACK, 0))
        sock.settimeout(1.0)
        target = (LOOPBACK, port)
        deadline = Deadline(seconds)
        done = 0
        cpu0, user0, t0 = cpu_now(), user_now(), time.perf_counter()
        burst_start = time.monotonic()
        for n in range(count):
            rid = n % 255 + 1
            if paced and rid == 1 and n:
                time.sleep(max(0.0, PACE_S - (time.monotonic() - burst_start)))
                burst_start = time.monotonic()
            template[11] = rid
            sock.sendto(template, target)
            answer = sock.recv(512)
            if answer[11] != rid or answer[25] != 0:
                raise RuntimeError("baseline: unexpected answer")
            done += 1
            if n % 256 == 0 and not deadline:
                break
        return done, time.perf_counter() - t0, cpu_now() - cpu0, user_now() - user0
    finally:
        sock.close()


async def client_loop(port: int, file_port: int, count: int, seconds: float,
                      **config: object) -> tuple[int, float, float, float]:
    """Ours: ``await client.read_status()`` one after the other (max_in_flight=1)."""
    client = HSESClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=1.0, **config))
    async with client:
        for _ in range(50):  # warm-up: first-use costs are start-up, not round trip
            await client.read_status()
        deadline = Deadline(seconds)
        done = 0
        cpu0, user0, t0 = cpu_now(), user_now(), time.perf_counter()
        for n in range(count):
            status = await client.read_status()
            done += 1
            if n % 256 == 0 and not deadline:
                break
        elapsed, cpu, user = time.perf_counter() - t0, cpu_now() - cpu0, user_now() - user0
        assert status.data1 is not None
        return done, elapsed, cpu, user


def blocking_client_loop(port: int, file_port: int, count: int, seconds: float,
                         **config: object) -> tuple[int, float, float, float]:
    """Ours, blocking: ``run(client.read_status())`` one after the other."""
    client = BlockingClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port,
                                         timeout=1.0, **config))
    with client:
        for _ in range(50):
            run_blocking(client.read_status())
        deadline = Deadline(seconds)
        done = 0
        cpu0, user0, t0 = cpu_now(), user_now(), time.perf_counter()
        for n in range(count):
            status = run_blocking(client.read_status())
            done += 1
            if n % 256 == 0 and not deadline:
                break
        elapsed, cpu, user = time.perf_counter() - t0, cpu_now() - cpu0, user_now() - user0
        assert status.data1 is not None
        return done, elapsed, cpu, user


def yrcom_available() -> bool:
    try:
        import yrcom  # noqa: F401
    except ImportError:
        return False
    return True


def yrcom_loop(port: int, count: int, seconds: float) -> tuple[int, float, float, float]:
    """The peer: yrcom's ``HsesClient.read_status()`` one after the other (its success path)."""
    import yrcom

    client = yrcom.HsesClient(LOOPBACK, port=port, timeout=1.0)
    with client:
        for _ in range(50):
            client.read_status()
        deadline = Deadline(seconds)
        done = 0
        cpu0, user0, t0 = cpu_now(), user_now(), time.perf_counter()
        for n in range(count):
            status = client.read_status()
            done += 1
            if n % 256 == 0 and not deadline:
                break
        elapsed, cpu, user = time.perf_counter() - t0, cpu_now() - cpu0, user_now() - user0
        assert "servo_on" in status
        return done, elapsed, cpu, user


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    # Many short rounds rather than a few long ones: the goal's figure is the blocking driver's
    # CPU over yrcom's in the same round, the median of those ratios (the VM's speed drifts by
    # 10-30 % within minutes: a ratio of two medians taken minutes apart moved +-8 % between runs).
    count = 200 if smoke else 600 if quick else 1_500
    rounds = 1 if smoke else 5 if quick else 15
    seconds = 2.0 if quick or smoke else 10.0
    # The four loops take turns, ``rounds`` times, and each figure is the median of its rounds:
    # on a shared machine a burst of other load then hits one round of each, not one loop.
    runs: dict[str, list[tuple[int, float, float, float]]] = {
        "base": [], "paced": [], "ours": [], "free": [], "floor": [], "one_pass": [],
        "blocking": [], "blocking_default": [], "yrcom": []}
    peer = yrcom_available()
    sim_cpu = {"base": 0.0, "ours": 0.0}
    with SimProcess(config={"motion": False}) as sim:
        port, file_port = sim.addresses[0]
        blocking_loop(port, 200, 5.0)  # warm-up of the simulator
        for _ in range(rounds):
            before = sim.cpu_seconds()
            runs["base"].append(blocking_loop(port, count, seconds))
            middle = sim.cpu_seconds()
            # At full speed, as the loop: id_reuse_age=0. By default an answered id stays unused
            # for 0.1 s (a late duplicate answer cannot be taken for a newer request), which
            # caps one port at 255 requests per 0.1 s: that pair is measured next.
            runs["free"].append(asyncio.run(client_loop(port, file_port, count, seconds, id_reuse_age=0.0)))
            sim_cpu["base"] += middle - before
            sim_cpu["ours"] += sim.cpu_seconds() - middle
            # The pair of the goal back to back, the one that goes first turning every round.
            pair = [lambda: runs["blocking"].append(blocking_client_loop(
                port, file_port, count, seconds, id_reuse_age=0.0))]
            if peer:
                pair.append(lambda: runs["yrcom"].append(yrcom_loop(port, count, seconds)))
            for measure in (pair if len(runs["blocking"]) % 2 == 0 else pair[::-1]):
                measure()
            runs["blocking_default"].append(blocking_client_loop(port, file_port, count, seconds))
            runs["paced"].append(blocking_loop(port, count, seconds, paced=True))
            runs["ours"].append(asyncio.run(client_loop(port, file_port, count, seconds)))
            runs["floor"].append(asyncio.run(asyncio_loop(port, count, seconds)))
            runs["one_pass"].append(asyncio.run(one_pass_loop(port, count, seconds)))

    def us(name: str) -> float:
        return statistics.median(cpu / done * 1e6 for done, _, cpu, _ in runs[name])

    def spread(name: str) -> str:  # min-max of the rounds, beside the median
        values = [cpu / done * 1e6 for done, _, cpu, _ in runs[name]]
        return f"{min(values):.1f}-{max(values):.1f}"

    def user_us(name: str) -> float:  # the interpreter's share; the rest is the kernel's
        return statistics.median(user / done * 1e6 for done, _, _, user in runs[name])

    def rate(name: str) -> float:
        return statistics.median(done / wall for done, wall, _, _ in runs[name])

    def total(name: str) -> int:
        return sum(done for done, _, _, _ in runs[name])

    b_us, p_us, o_us, f_us = us("base"), us("paced"), us("ours"), us("free")
    a_us = us("floor")
    codec = codec_costs(2_000 if quick or smoke else 20_000)
    k_us = us("blocking")
    rows = []
    if peer:
        y_us = us("yrcom")
        # The goal's figure: the median of the ratios of the same round (see run's first lines).
        ratios = [(k[2] / k[0]) / (y[2] / y[0]) for k, y in zip(runs["blocking"], runs["yrcom"])]
        ratio = statistics.median(ratios)
        rows += [
            Row(NAME, "blocking driver: CPU per request", ratio * y_us, "us", y_us, "yrcom 0.3.1",
                goals.REQUEST_CPU.text, goals.REQUEST_CPU.met(ratio),
                {"range_us": spread("blocking"), "yrcom_range_us": spread("yrcom"),
                 "rounds": rounds, "both": "full speed (id_reuse_age=0)",
                 "blocking_loop_us": b_us, "median_us": k_us,
                 "ratio": "median of the per-round ratios "
                          f"{min(ratios):.2f}-{max(ratios):.2f}x (the figure is yrcom's median times it)"}),
            Row(NAME, "yrcom 0.3.1: CPU per request", y_us, "us", b_us, "blocking socket loop",
                extra={"range_us": spread("yrcom"), "requests_per_s": rate("yrcom")}),
            Row(NAME, "asyncio client (the app's): CPU per request", f_us, "us", y_us,
                "yrcom 0.3.1", extra={"range_us": spread("free")}),
        ]
    return rows + [
        Row(NAME, "blocking driver: CPU per request, against the floor", k_us, "us", b_us,
            "blocking socket loop", extra={"range_us": spread("blocking"),
                                           "loop_range_us": spread("base"),
                                           "requests_per_s": rate("blocking")}),
        Row(NAME, "blocking driver, default id_reuse_age (12 s, ports rotated)",
            us("blocking_default"), "us", b_us, "blocking socket loop",
            extra={"range_us": spread("blocking_default"),
                   "requests_per_s": rate("blocking_default")}),
        Row(NAME, "client CPU per request", f_us, "us", b_us, "blocking socket loop", "<= 1.5x",
            f_us <= 1.5 * b_us, {"requests": total("free"), "baseline_requests": total("base"),
                                 "rounds": rounds, "both": "full speed (client id_reuse_age=0)",
                                 "user_us": user_us("free"), "baseline_user_us": user_us("base"),
                                 "floor_user_us": user_us("floor")}),
        Row(NAME, "requests per second", rate("free"), "req/s", rate("base"), "blocking socket loop",
            extra={"sim_cpu_us_per_request": sim_cpu["ours"] / total("free") * 1e6,
                   "sim_cpu_us_per_request_baseline": sim_cpu["base"] / total("base") * 1e6}),
        Row(NAME, "client CPU per request, default id_reuse_age (<= 2550 req/s)", o_us, "us", p_us,
            "blocking loop paced the same", extra={"requests_per_s": rate("ours"),
                                                   "paced_loop_requests_per_s": rate("paced")}),
        Row(NAME, "asyncio floor: CPU per request", a_us, "us", b_us, "blocking socket loop",
            extra={"what": "a bare asyncio DatagramProtocol loop, no ids, no decoding",
                   "requests_per_s": rate("floor")}),
        Row(NAME, "asyncio floor, one pass per answer: CPU per request", us("one_pass"), "us", b_us,
            "blocking socket loop",
            extra={"what": "a raw socket whose reader callback resumes the task (Waiter), no ids, no decoding",
                   "requests_per_s": rate("one_pass")}),
        Row(NAME, "codec CPU per status read (build, encode, decode)", codec["status_us"], "us",
            codec["bare_struct_us"], "bare struct pack/unpack",
            extra={"position_read_us": codec["position_us"], "file_block_us": codec["file_block_us"]}),
    ]


class _Minimal:
    """The floor of asyncio itself: a DatagramProtocol that resolves one future per answer."""

    def __init__(self) -> None:
        self.waiter: asyncio.Future | None = None
        self.transport = None

    def connection_made(self, transport) -> None:
        self.transport = transport

    def datagram_received(self, data: bytes, addr) -> None:
        if self.waiter is not None and not self.waiter.done():
            self.waiter.set_result(data)

    def error_received(self, exc) -> None:
        pass

    def connection_lost(self, exc) -> None:
        pass


async def asyncio_loop(port: int, count: int, seconds: float) -> tuple[int, float, float, float]:
    """A second reference: a bare asyncio DatagramProtocol loop (no ids kept, no decoding).

    The reference loops repeat one skeleton on purpose: a shared helper would put its own call
    into every request they measure."""
    loop = asyncio.get_running_loop()
    transport, proto = await loop.create_datagram_endpoint(_Minimal, local_addr=(LOOPBACK, 0))
    template = bytearray(read_status().request(1).encode())
    target = (LOOPBACK, port)
    try:
        deadline = Deadline(seconds)
        done = 0
        cpu0, user0, t0 = cpu_now(), user_now(), time.perf_counter()
        for n in range(count):
            rid = n % 255 + 1
            template[11] = rid
            proto.waiter = loop.create_future()
            transport.sendto(bytes(template), target)
            answer = await proto.waiter
            if answer[11] != rid:
                raise RuntimeError("asyncio baseline: unexpected answer")
            done += 1
            if n % 256 == 0 and not deadline:
                break
        return done, time.perf_counter() - t0, cpu_now() - cpu0, user_now() - user0
    finally:
        transport.close()


async def one_pass_loop(port: int, count: int, seconds: float) -> tuple[int, float, float, float]:
    """The least an asyncio request loop can do: a raw non-blocking socket, its reader callback
    resuming the waiting task in the same pass (hses_tui.client.waiter.Waiter), no ids kept, no
    decoding, no timeout. What our client adds to a round trip is the distance from this."""
    loop = asyncio.get_running_loop()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((LOOPBACK, 0))
    sock.setblocking(False)
    slot: list[Waiter | None] = [None]

    def readable() -> None:
        try:
            data = sock.recv(512)
        except OSError:
            return
        waiter, slot[0] = slot[0], None
        if waiter is not None:
            waiter.set_result(data, now=True)

    loop.add_reader(sock.fileno(), readable)
    template = bytearray(read_status().request(1).encode())
    target = (LOOPBACK, port)
    try:
        deadline = Deadline(seconds)
        done = 0
        cpu0, user0, t0 = cpu_now(), user_now(), time.perf_counter()
        for n in range(count):
            rid = n % 255 + 1
            template[11] = rid
            waiter = slot[0] = Waiter(loop)
            sock.sendto(template, target)
            answer = await waiter
            if answer[11] != rid:
                raise RuntimeError("one-pass baseline: unexpected answer")
            done += 1
            if n % 256 == 0 and not deadline:
                break
        return done, time.perf_counter() - t0, cpu_now() - cpu0, user_now() - user0
    finally:
        loop.remove_reader(sock.fileno())
        sock.close()
