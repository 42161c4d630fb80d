"""A lossy UDP proxy that is not the simulator's fault code: it repeats answers late.

Client -> proxy -> controller, and back. Each client source port gets its own upstream socket
(as a NAT does), so the controller sees one peer per client port and answers reach the port
that asked. With probability ``late_duplicate`` an answer is forwarded at once and a copy of it
``delay_ms`` = (low, high) ms later, uniform, seeded: what a Wi-Fi bridge or a VPN does
(PROTOCOL.md §10, issue 9). Nothing else is changed, dropped or decoded.

    async with LateDuplicateProxy(sim.robot_address, 0.3, (100, 2000), seed=1) as proxy:
        client = HSESClient(ClientConfig(*proxy.address, ...))
"""

from __future__ import annotations

import asyncio
import random
from typing import Any

__all__ = ["LateDuplicateProxy"]


class _Downstream(asyncio.DatagramProtocol):
    """The side the client talks to."""

    def __init__(self, proxy: "LateDuplicateProxy") -> None:
        self.proxy = proxy

    def datagram_received(self, data: bytes, addr: Any) -> None:
        self.proxy._from_client(data, addr)


class _Upstream(asyncio.DatagramProtocol):
    """One socket towards the controller per client port."""

    def __init__(self, proxy: "LateDuplicateProxy", client: Any) -> None:
        self.proxy, self.client = proxy, client
        self.transport: asyncio.DatagramTransport | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = transport  # type: ignore[assignment]

    def datagram_received(self, data: bytes, addr: Any) -> None:
        self.proxy._from_controller(data, self.client)

    def error_received(self, exc: Exception) -> None:
        pass  # the controller's port went away: the client times out, as it would


class LateDuplicateProxy:
    """``address``: where the client sends; ``sent`` / ``copies``: answers forwarded / repeated."""

    def __init__(self, target: tuple[str, int], late_duplicate: float,
                 delay_ms: tuple[float, float] = (100.0, 10_000.0), seed: int = 0,
                 host: str = "127.0.0.1") -> None:
        self.target, self.late_duplicate, self.delay_ms = target, late_duplicate, delay_ms
        self.host = host
        self.rng = random.Random(seed)
        self.sent = 0
        self.copies = 0
        self.scheduled = 0
        self._down: asyncio.DatagramTransport | None = None
        self._up: dict[Any, _Upstream] = {}
        self._pending: dict[Any, list[bytes]] = {}
        self._closed = False

    async def start(self) -> "LateDuplicateProxy":
        loop = asyncio.get_running_loop()
        self._down, _ = await loop.create_datagram_endpoint(lambda: _Downstream(self),
                                                            local_addr=(self.host, 0))
        return self

    @property
    def address(self) -> tuple[str, int]:
        assert self._down is not None
        return self._down.get_extra_info("sockname")[:2]

    def _from_client(self, data: bytes, client: Any) -> None:
        up = self._up.get(client)
        if up is None:
            up = self._up[client] = _Upstream(self, client)
            self._pending[client] = [data]
            asyncio.get_running_loop().create_task(self._open_upstream(up))
        elif up.transport is None:
            self._pending[client].append(data)
        else:
            up.transport.sendto(data, self.target)

    async def _open_upstream(self, up: _Upstream) -> None:
        loop = asyncio.get_running_loop()
        await loop.create_datagram_endpoint(lambda: up, local_addr=(self.host, 0))
        assert up.transport is not None
        if self._closed:
            up.transport.close()
            return
        for data in self._pending.pop(up.client, []):
            up.transport.sendto(data, self.target)

    def _from_controller(self, data: bytes, client: Any) -> None:
        if self._closed or self._down is None:
            return
        self._down.sendto(data, client)
        self.sent += 1
        if self.late_duplicate and self.rng.random() < self.late_duplicate:
            low, high = self.delay_ms
            delay = self.rng.uniform(low, high) / 1000
            self.scheduled += 1
            asyncio.get_running_loop().call_later(delay, self._repeat, data, client)

    @property
    def pending(self) -> int:
        """Copies scheduled and not yet sent."""
        return self.scheduled - self.copies

    def _repeat(self, data: bytes, client: Any) -> None:
        self.copies += 1
        if not self._closed and self._down is not None:
            self._down.sendto(data, client)

    async def close(self) -> None:
        self._closed = True  # copies still scheduled find it closed and are dropped
        for up in self._up.values():
            if up.transport is not None:
                up.transport.close()
        if self._down is not None:
            self._down.close()

    async def __aenter__(self) -> "LateDuplicateProxy":
        return await self.start()

    async def __aexit__(self, *exc: object) -> None:
        await self.close()
