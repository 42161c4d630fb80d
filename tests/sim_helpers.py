"""Shared fixtures for tests that need a simulated controller on loopback (127.0.0.1 only).

    async with running_sim(SimConfig(motion=False)) as sim:
        host, port = sim.robot_address
        ...
        await wait_until(lambda: sim.state.servo)

``wait_until`` is a condition wait with a deadline, not a sleep used as synchronisation.
``UDPPeer`` is a raw datagram socket for tests that speak bytes to the simulator.
"""

from __future__ import annotations

import asyncio
import contextlib
import inspect
import time
from typing import Any, AsyncIterator, Callable

from hses_tui.sim import Faults, RunningSimulator, SimConfig, Simulator, serve

LOOPBACK = "127.0.0.1"


@contextlib.asynccontextmanager
async def running_sim(config: SimConfig | None = None, faults: Faults | None = None,
                      simulator: Simulator | None = None) -> AsyncIterator[RunningSimulator]:
    """A RunningSimulator bound to 127.0.0.1 on two free ports; closed on exit.

    The default config has ``motion=False`` so that nothing changes unless the test changes it.
    """
    sim = simulator or Simulator(config or SimConfig(motion=False))
    running = await serve(sim, host=LOOPBACK, robot_port=0, file_port=0, faults=faults)
    try:
        yield running
    finally:
        await running.close()


async def wait_until(predicate: Callable[[], Any], timeout: float = 5.0, message: str = "") -> Any:
    """Poll ``predicate`` (sync or async) every few ms until it is truthy; return its value.
    Raises AssertionError after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    delay = 0.005
    while True:
        value = predicate()
        if inspect.isawaitable(value):
            value = await value
        if value:
            return value
        if time.monotonic() >= deadline:
            raise AssertionError(message or f"condition not met within {timeout} s: {predicate!r}")
        await asyncio.sleep(delay)
        delay = min(delay * 2, 0.02)


class _Receiver(asyncio.DatagramProtocol):
    def __init__(self) -> None:
        self.queue: asyncio.Queue[tuple[bytes, Any]] = asyncio.Queue()

    def datagram_received(self, data: bytes, addr: Any) -> None:
        self.queue.put_nowait((data, addr))


class UDPPeer:
    """A raw UDP socket on 127.0.0.1: ``send(bytes)`` to a fixed address, ``recv(timeout)`` the next datagram."""

    def __init__(self, transport: asyncio.DatagramTransport, receiver: _Receiver, target: tuple[str, int]) -> None:
        self.transport = transport
        self._receiver = receiver
        self.target = target

    @classmethod
    async def open(cls, target: tuple[str, int]) -> "UDPPeer":
        loop = asyncio.get_running_loop()
        transport, receiver = await loop.create_datagram_endpoint(_Receiver, local_addr=(LOOPBACK, 0))
        return cls(transport, receiver, target)  # type: ignore[arg-type]

    @property
    def address(self) -> tuple[str, int]:
        return self.transport.get_extra_info("sockname")[:2]

    def send(self, datagram: bytes) -> None:
        self.transport.sendto(datagram, self.target)

    async def recv(self, timeout: float = 2.0) -> bytes:
        """The next datagram; AssertionError if none arrives within ``timeout``."""
        try:
            data, _ = await asyncio.wait_for(self._receiver.queue.get(), timeout)
        except asyncio.TimeoutError:
            raise AssertionError(f"no datagram within {timeout} s") from None
        return data

    async def exchange(self, datagram: bytes, timeout: float = 2.0) -> bytes:
        self.send(datagram)
        return await self.recv(timeout)

    def pending(self) -> int:
        """Datagrams received and not yet read."""
        return self._receiver.queue.qsize()

    def close(self) -> None:
        self.transport.close()


@contextlib.asynccontextmanager
async def udp_peer(target: tuple[str, int]) -> AsyncIterator[UDPPeer]:
    peer = await UDPPeer.open(target)
    try:
        yield peer
    finally:
        peer.close()


__all__ = ["LOOPBACK", "UDPPeer", "running_sim", "udp_peer", "wait_until"]
