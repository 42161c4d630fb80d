"""The simulator on UDP (ports 10040 / 10041) with seeded fault injection (PROTOCOL.md §10, issue 5)."""

from __future__ import annotations

import asyncio
import logging
import random
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any

from hses_tui.protocol import AnswerPacket, Division

from .simulator import Simulator

log = logging.getLogger(__name__)


@dataclass
class Faults:
    """Network and controller faults, applied per datagram with a seeded RNG (so runs repeat).

    Probabilities are 0..1: ``loss`` (each request and each answer is dropped independently;
    ``request_loss`` / ``answer_loss`` override it for one direction, e.g. answer loss alone makes
    a write's outcome unknown although it was applied),
    ``duplicate`` (an answer is sent twice), ``late_duplicate`` (a copy of an answer is sent
    again ``late_duplicate_ms`` = (low, high) ms later, uniform: a Wi-Fi bridge or VPN repeating a
    datagram seconds late; PROTOCOL.md §10), ``reorder`` (an answer is held back and sent after the
    next one, or after ``reorder_hold_ms``), ``corrupt`` (one byte of an answer flipped), ``truncate`` (an answer cut
    short), ``stray`` (the previous answer on that port, with its old request id, is sent again
    just before an answer: a late answer to someone else's request), ``error_everything`` (a request is answered 0x1F + ``error_code`` instead of executed).
    ``delay_ms`` + uniform(0, ``jitter_ms``) delays every answer, and with probability ``spike``
    an answer is delayed ``spike_ms`` more (a delay spike, e.g. longer than the client's timeout); ``service_ms`` is the controller's
    per-request service time (~10-20 ms on real ones): each request is executed that long after it
    arrives, overlapping with others (bursts pay it once), or strictly one after the other when
    ``service_serial`` is set (a burst of n pays n service times; §10 says only one command is
    processed at a time, but yrcom's bursts suggest the wait overlaps [?]). ``file_port_silent`` / ``robot_port_silent`` drop everything on that port.
    ``stats`` counts what was done.
    """

    loss: float = 0.0
    request_loss: float | None = None
    answer_loss: float | None = None
    stray: float = 0.0
    duplicate: float = 0.0
    late_duplicate: float = 0.0
    late_duplicate_ms: tuple[float, float] = (100.0, 10_000.0)
    reorder: float = 0.0
    delay_ms: float = 0.0
    jitter_ms: float = 0.0
    spike: float = 0.0
    spike_ms: float = 0.0
    corrupt: float = 0.0
    truncate: float = 0.0
    service_ms: float = 0.0
    service_serial: bool = False
    file_port_silent: bool = False
    robot_port_silent: bool = False
    error_everything: float = 0.0
    error_code: int = 0xCFFF
    reorder_hold_ms: float = 50.0
    seed: int = 0
    rng: random.Random = field(init=False, repr=False, compare=False)
    stats: Counter[str] = field(init=False, repr=False, compare=False, default_factory=Counter)

    def __post_init__(self) -> None:
        self.rng = random.Random(self.seed)

    def hit(self, probability: float) -> bool:
        return bool(probability) and self.rng.random() < float(probability)

    def reseed(self, seed: int) -> None:
        self.seed = seed
        self.rng = random.Random(seed)


class _Port(asyncio.DatagramProtocol):
    def __init__(self, owner: "RunningSimulator", division: int) -> None:
        self.owner = owner
        self.division = division
        self.transport: asyncio.DatagramTransport | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = transport  # type: ignore[assignment]

    def datagram_received(self, data: bytes, addr: Any) -> None:
        self.owner._incoming(self, data, addr)

    def error_received(self, exc: Exception) -> None:  # ICMP port unreachable from a gone client
        log.debug("simulator port error: %s", exc)


class RunningSimulator:
    """A Simulator bound to two UDP ports; ``faults`` and ``silent`` may be changed while it runs."""

    def __init__(self, sim: Simulator, faults: Faults) -> None:
        self.sim = sim
        self.faults = faults
        self.silent = False
        self.robot: _Port | None = None
        self.file: _Port | None = None
        self._queue: asyncio.Queue[tuple[_Port, bytes, Any]] = asyncio.Queue()
        self._worker: asyncio.Task[None] | None = None
        self._held: tuple[_Port, bytes, Any] | None = None
        self._held_timer: asyncio.TimerHandle | None = None
        self._last_answer: dict[int, tuple[bytes, Any]] = {}
        self._last_tick = time.monotonic()
        self._closed = False
        # The robot-port datagrams that reached the controller (not lost on the way), oldest
        # first: a test reads the order commands arrived in (a HOLD before a read's retry).
        self.arrivals: deque[bytes] = deque(maxlen=512)

    @property
    def robot_address(self) -> tuple[str, int]:
        assert self.robot and self.robot.transport
        return self.robot.transport.get_extra_info("sockname")[:2]

    @property
    def file_address(self) -> tuple[str, int]:
        assert self.file and self.file.transport
        return self.file.transport.get_extra_info("sockname")[:2]

    @property
    def state(self) -> Any:
        return self.sim.state

    @property
    def counters(self) -> Any:
        return self.sim.counters

    # -- receive ------------------------------------------------------------------------------------------
    def _incoming(self, port: _Port, data: bytes, addr: Any) -> None:
        f = self.faults
        if self.silent or (port is self.file and f.file_port_silent) or (port is self.robot and f.robot_port_silent):
            f.stats["silent_drop"] += 1
            return
        if f.hit(f.loss if f.request_loss is None else f.request_loss):
            f.stats["lost_request"] += 1
            return
        if port is self.robot:
            self.arrivals.append(data)
        if f.service_ms > 0 and not f.service_serial:
            asyncio.get_running_loop().call_later(f.service_ms / 1000, self._process_later, port, data, addr)
            return
        if f.service_ms > 0:
            self._queue.put_nowait((port, data, addr))
            if self._worker is None or self._worker.done():
                self._worker = asyncio.get_running_loop().create_task(self._serve_queue())
            return
        self._process(port, data, addr)

    async def _serve_queue(self) -> None:
        """One request at a time, each taking ``service_ms`` (a controller is not concurrent, §10)."""
        while not self._queue.empty() and not self._closed:
            port, data, addr = self._queue.get_nowait()
            await asyncio.sleep(self.faults.service_ms / 1000)
            if self.silent:
                continue
            self._process(port, data, addr)

    def _process_later(self, port: _Port, data: bytes, addr: Any) -> None:
        if self._closed or self.silent or self._port_closed(port):
            return
        self._process(port, data, addr)

    def _port_closed(self, port: _Port) -> bool:
        return port.transport is None or port.transport.is_closing()

    def _process(self, port: _Port, data: bytes, addr: Any) -> None:
        if self.sim.config.motion:
            now = time.monotonic()
            # time advances lazily, on traffic; a long idle spell counts as at most a minute
            self.sim.tick(min(now - self._last_tick, 60.0))
            self._last_tick = now
        f = self.faults
        if f.hit(f.error_everything):
            req, early = self.sim.check_frame(data, port.division)
            answers = early if req is None else [
                AnswerPacket(port.division, req.request_id, req.service | 0x80, 0x1F, (f.error_code,)).encode()]
            f.stats["error_answer"] += 1
        elif port is self.robot:
            answers = self.sim.handle_robot(data, addr)
        else:
            answers = self.sim.handle_file(data, addr)
        for answer in answers:
            self._send(port, answer, addr)

    # -- send ---------------------------------------------------------------------------------------------
    def _send(self, port: _Port, answer: bytes, addr: Any) -> None:
        f = self.faults
        previous = self._last_answer.get(id(port))
        self._last_answer[id(port)] = (answer, addr)
        if f.hit(f.loss if f.answer_loss is None else f.answer_loss):
            f.stats["lost_answer"] += 1
            return
        if previous is not None and previous[1] == addr and f.hit(f.stray):
            f.stats["stray"] += 1
            self._emit(port, previous[0], addr)
        if f.hit(f.corrupt):
            pos = f.rng.randrange(len(answer))
            answer = answer[:pos] + bytes([answer[pos] ^ (1 << f.rng.randrange(8))]) + answer[pos + 1:]
            f.stats["corrupted"] += 1
        if f.hit(f.truncate):
            answer = answer[: f.rng.randrange(len(answer))]
            f.stats["truncated"] += 1
        if f.hit(f.late_duplicate):
            f.stats["late_duplicated"] += 1
            low, high = f.late_duplicate_ms
            asyncio.get_running_loop().call_later(f.rng.uniform(low, high) / 1000, self._send_late,
                                                  port, answer, addr)
        copies = 2 if f.hit(f.duplicate) else 1
        if copies == 2:
            f.stats["duplicated"] += 1
        if f.hit(f.reorder) and self._held is None:
            f.stats["reordered"] += 1
            self._held = (port, answer, addr)
            self._held_timer = asyncio.get_running_loop().call_later(f.reorder_hold_ms / 1000, self._flush_held)
            return
        for _ in range(copies):
            self._emit(port, answer, addr)
        self._flush_held()

    def _flush_held(self) -> None:
        if self._held_timer is not None:
            self._held_timer.cancel()
            self._held_timer = None
        if self._held is not None:
            port, answer, addr = self._held
            self._held = None
            self._emit(port, answer, addr)

    def _emit(self, port: _Port, answer: bytes, addr: Any) -> None:
        f = self.faults
        delay = f.delay_ms + (f.rng.uniform(0, f.jitter_ms) if f.jitter_ms else 0.0)
        if f.hit(f.spike):
            f.stats["spiked"] += 1
            delay += f.spike_ms
        if delay > 0:
            asyncio.get_running_loop().call_later(delay / 1000, self._sendto, port, answer, addr)
        else:
            self._sendto(port, answer, addr)

    def _send_late(self, port: _Port, answer: bytes, addr: Any) -> None:
        self.faults.stats["late_duplicates_due"] += 1  # sent, or dropped if silent or closed
        self._sendto(port, answer, addr)

    def _sendto(self, port: _Port, answer: bytes, addr: Any) -> None:
        if self._closed or self.silent or port.transport is None or port.transport.is_closing():
            return
        port.transport.sendto(answer, addr)

    # -- lifecycle ----------------------------------------------------------------------------------------
    async def restart(self, silent_for: float = 2.0, power_cycle: bool = False) -> None:
        """Go silent for a while (drops everything, aborts file transfers), then answer again.
        ``power_cycle`` also does what a reboot does to the cell: servo off, playback stopped."""
        self.silent = True
        self.sim.files.abort_all()
        while not self._queue.empty():
            self._queue.get_nowait()
        self._held = None
        if self._held_timer is not None:
            self._held_timer.cancel()
        try:
            await asyncio.sleep(silent_for)
        finally:
            if power_cycle:
                st = self.sim.state
                st.running = False
                st.servo = False
                st.hold_command = False
                self.sim.motion.stop()
            self.silent = False

    async def close(self) -> None:
        self._closed = True
        if self._worker is not None:
            self._worker.cancel()
            try:
                await self._worker
            except (asyncio.CancelledError, Exception):
                pass
        for port in (self.robot, self.file):
            if port is not None and port.transport is not None:
                port.transport.close()

    async def __aenter__(self) -> "RunningSimulator":
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()


async def serve(sim: Simulator, host: str = "127.0.0.1", robot_port: int = 0, file_port: int = 0,
                faults: Faults | None = None) -> RunningSimulator:
    """Bind the simulator to UDP; port 0 picks a free port (see ``robot_address`` / ``file_address``)."""
    loop = asyncio.get_running_loop()
    running = RunningSimulator(sim, faults or Faults())
    _, robot = await loop.create_datagram_endpoint(lambda: _Port(running, Division.ROBOT),
                                                   local_addr=(host, robot_port))
    try:
        _, file = await loop.create_datagram_endpoint(lambda: _Port(running, Division.FILE),
                                                      local_addr=(host, file_port))
    except BaseException:
        if robot.transport:
            robot.transport.close()
        raise
    running.robot, running.file = robot, file
    return running
