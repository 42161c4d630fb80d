"""UDP endpoint of one controller port: request ids, answer matching, discard counting.

Every exchange (one robot command, or one whole file transfer) owns a request id from 1..255
(PROTOCOL.md §10: one byte, wraps). An id is never given to two exchanges in flight, and an id
whose answer timed out is kept out of use for a while, so a late answer to it can never be taken
for the answer to a newer request. An answered id is also kept out of use for ``reuse_age``
seconds (0.1 s by default): a duplicated answer may trail the first copy, and must find its id
closed (discarded as a duplicate), never reopened by a new request.
"""

from __future__ import annotations

import asyncio
import collections
import ipaddress
import socket
import time
from typing import Callable

from hses_tui.protocol import AnswerPacket, Division, ProtocolError, decode_answer

from .link import LinkStats

__all__ = ["Channel", "Exchange", "open_channel", "resolve"]

FIRST_ID = 1
LAST_ID = 255
# How long an id that timed out stays out of use (a late answer may still be in the network).
QUARANTINE_S = 30.0
# ...but never more than half the ids at once: under heavy loss the oldest is released first, so
# the others keep cycling (a late answer that trails 127 newer timeouts is not worth a stall).
QUARANTINE_MAX = 127
# Ids of recently finished exchanges: a second answer to them is a duplicate, not a stray.
RECENT_IDS = 64
INBOX_LIMIT = 64
REUSE_AGE_S = 0.1


class Exchange:
    """One request id in flight and the answers that arrive for it."""

    __slots__ = ("channel", "request_id", "service", "handler", "on_abort", "_inbox", "_waiter",
                 "_closed")

    def __init__(self, channel: "Channel", request_id: int, service: int | None = None) -> None:
        self.channel = channel
        self.request_id = request_id
        self.service = service  # the answer service expected (request service | 0x80), or any
        # A callback that takes every answer as it arrives (file transfers answer each block
        # from the socket callback); None: answers queue up for receive().
        self.handler: Callable[[AnswerPacket], None] | None = None
        self.on_abort: Callable[[BaseException], None] | None = None  # the handler's way out
        self._inbox: collections.deque[AnswerPacket] = collections.deque()
        self._waiter: asyncio.Future[AnswerPacket] | None = None
        self._closed = False

    def send(self, datagram: bytes) -> None:
        """Send one datagram of this exchange (request, ACK or data block)."""
        self.channel.send(datagram)

    def _deliver(self, answer: AnswerPacket) -> None:
        if self.handler is not None:
            self.handler(answer)
            return
        waiter = self._waiter
        if waiter is not None and not waiter.done():
            waiter.set_result(answer)
        elif len(self._inbox) < INBOX_LIMIT:
            self._inbox.append(answer)
        else:
            self.channel.stats.discarded_duplicate += 1

    async def receive(self, timeout: float) -> AnswerPacket:
        """The next answer for this id; ``TimeoutError`` if none arrives within ``timeout``."""
        if self._inbox:
            return self._inbox.popleft()
        loop = self.channel.loop
        waiter = loop.create_future()
        self._waiter = waiter
        # call_later is much cheaper than asyncio.wait_for (no extra task per request).
        handle = loop.call_later(timeout, _expire, waiter)
        try:
            return await waiter
        finally:
            handle.cancel()
            self._waiter = None

    def close(self, *, timed_out: bool = False) -> None:
        """Release the id. A timed-out id is quarantined; any answer still coming is discarded."""
        if not self._closed:
            self._closed = True
            self.channel._release(self, timed_out)

    def __enter__(self) -> "Exchange":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(timed_out=exc_type is not None and issubclass(exc_type, TimeoutError))


def _expire(waiter: asyncio.Future) -> None:
    if not waiter.done():
        waiter.set_exception(TimeoutError())


class Channel(asyncio.DatagramProtocol):
    """The socket for one controller port, shared by every exchange on it."""

    def __init__(self, remote: tuple[str, int], division: int, stats: LinkStats,
                 reuse_age: float = REUSE_AGE_S) -> None:
        self.remote = remote
        self.reuse_age = reuse_age
        self._released_at: dict[int, float] = {}
        self.division = division
        self.stats = stats
        self.loop = asyncio.get_running_loop()
        self.transport: asyncio.DatagramTransport | None = None
        self._in_flight: dict[int, Exchange] = {}
        self._quarantine: dict[int, float] = {}
        self._recent: collections.OrderedDict[int, None] = collections.OrderedDict()
        self._next_id = FIRST_ID
        self.closed = False
        self.on_send: Callable[[bytes], None] | None = None

    # -- asyncio.DatagramProtocol ---------------------------------------------------------------
    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = transport  # type: ignore[assignment]

    def connection_lost(self, exc: Exception | None) -> None:
        self.closed = True

    def error_received(self, exc: Exception) -> None:
        # ICMP errors on an unconnected socket carry no request id; the waiting exchange will
        # simply time out, which is the honest outcome.
        pass

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        stats = self.stats
        if (addr[0], addr[1]) != self.remote:
            stats.discarded_foreign += 1
            return
        try:
            answer = decode_answer(data)
        except ProtocolError:
            stats.discarded_malformed += 1
            return
        if answer.division != self.division:
            stats.discarded_foreign += 1
            return
        exchange = self._in_flight.get(answer.request_id)
        if exchange is not None:
            if exchange.service is not None and answer.service != exchange.service:
                stats.discarded_foreign += 1  # right id, wrong command: not our answer
                return
            exchange._deliver(answer)
        elif answer.request_id in self._quarantine:
            stats.discarded_late += 1
        elif answer.request_id in self._recent:
            stats.discarded_duplicate += 1
        else:
            stats.discarded_foreign += 1

    # -- exchanges ------------------------------------------------------------------------------
    async def open_exchange(self, service: int | None = None) -> Exchange:
        """Allocate a free request id (1..255, wrapping) and register it.

        ``service`` is the request's service: only answers carrying ``service | 0x80`` are
        delivered. Waits (briefly) when every id was used within ``reuse_age``.
        """
        exchange = self.try_open_exchange(service)
        while exchange is None:
            _, wait = self._allocate(probe=True)
            await asyncio.sleep(wait)  # a rate limit: at most 255 ids per reuse_age
            exchange = self.try_open_exchange(service)
        return exchange

    def try_open_exchange(self, service: int | None = None) -> Exchange | None:
        """``open_exchange`` without waiting: None when every free id is too fresh."""
        request_id, _ = self._allocate()
        if request_id is None:
            return None
        exchange = Exchange(self, request_id, None if service is None else service | 0x80)
        self._in_flight[request_id] = exchange
        self._recent.pop(request_id, None)
        return exchange

    def _fresh_for(self, request_id: int, now: float) -> float | None:
        """Seconds until a free, unquarantined id may be reused; None if it is not such an id."""
        if request_id in self._in_flight or request_id in self._quarantine:
            return None
        released = self._released_at.get(request_id)
        return 0.0 if released is None else max(0.0, self.reuse_age - (now - released))

    def _allocate(self, probe: bool = False) -> tuple[int | None, float]:
        now = time.monotonic()
        candidate = self._next_id
        wait = self._fresh_for(candidate, now)
        if wait == 0.0 and not probe:  # the usual case
            self._next_id = candidate % LAST_ID + 1
            return candidate, 0.0
        if wait:
            # Ids go out in turn, so the next one is normally the one released longest ago: when
            # it and its successor are both too fresh, so is every id. Wait for it rather than
            # scan all 255 (that scan ran twice per request at the rate limit: bench/RESULTS.md).
            following = self._fresh_for(candidate % LAST_ID + 1, now)
            if following is None or following > 0.0:
                return None, max(wait, 0.001)
        oldest: tuple[float, int] | None = None
        youngest_wait = self.reuse_age
        for _ in range(LAST_ID):
            if candidate not in self._in_flight:
                since = self._quarantine.get(candidate)
                if since is None or now - since >= QUARANTINE_S:
                    released = self._released_at.get(candidate)
                    if released is None or now - released >= self.reuse_age:
                        if probe:
                            return None, 0.0
                        self._quarantine.pop(candidate, None)
                        self._next_id = candidate % LAST_ID + 1
                        return candidate, 0.0
                    youngest_wait = min(youngest_wait, self.reuse_age - (now - released))
                elif oldest is None or since < oldest[0]:
                    oldest = (since, candidate)
            candidate = candidate % LAST_ID + 1
        if len(self._in_flight) + len(self._quarantine) < LAST_ID:
            return None, max(youngest_wait, 0.001)  # some ids are merely too fresh: wait
        if oldest is None:
            raise RuntimeError("all 255 request ids are in flight")  # max_in_flight prevents it
        if probe:
            return None, 0.0
        # Every free id is quarantined (heavy loss): reuse the one that timed out longest ago.
        del self._quarantine[oldest[1]]
        self._next_id = oldest[1] % LAST_ID + 1
        return oldest[1], 0.0

    def _release(self, exchange: Exchange, timed_out: bool) -> None:
        if self._in_flight.get(exchange.request_id) is exchange:
            del self._in_flight[exchange.request_id]
        self._released_at[exchange.request_id] = time.monotonic()
        if timed_out:
            self._quarantine.pop(exchange.request_id, None)
            self._quarantine[exchange.request_id] = time.monotonic()
            while len(self._quarantine) > QUARANTINE_MAX:
                del self._quarantine[next(iter(self._quarantine))]
        else:
            self._recent[exchange.request_id] = None
            if len(self._recent) > RECENT_IDS:
                self._recent.popitem(last=False)

    def send(self, datagram: bytes) -> None:
        if self.transport is None or self.closed:
            raise ConnectionError("the client is closed")
        self.transport.sendto(datagram, self.remote)
        self.stats.sent += 1
        if self.on_send is not None:
            self.on_send(datagram)

    def close(self) -> None:
        self.closed = True
        if self.transport is not None:
            self.transport.close()
        for exchange in list(self._in_flight.values()):
            error = ConnectionError("the client was closed")
            waiter = exchange._waiter
            if waiter is not None and not waiter.done():
                waiter.set_exception(error)
            if exchange.on_abort is not None:
                exchange.on_abort(error)


async def resolve(host: str, port: int) -> tuple[str, int, int]:
    """(ip, port, family) of ``host``; raises OSError with the resolver's reason."""
    loop = asyncio.get_running_loop()
    infos = await loop.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    family, _, _, _, sockaddr = infos[0]
    return sockaddr[0], sockaddr[1], family


async def open_channel(host: str, port: int, division: Division | int,
                       stats: LinkStats, reuse_age: float = REUSE_AGE_S) -> Channel:
    """An unconnected UDP socket for one controller port.

    Unconnected so that datagrams from other addresses reach us and are counted as foreign
    instead of vanishing in the kernel. Bound to loopback when the controller is on loopback.
    """
    ip, port, family = await resolve(host, port)
    loopback = ipaddress.ip_address(ip.split("%")[0]).is_loopback
    if family == socket.AF_INET6:
        local = ("::1" if loopback else "::", 0)
    else:
        local = ("127.0.0.1" if loopback else "0.0.0.0", 0)
    loop = asyncio.get_running_loop()
    _, channel = await loop.create_datagram_endpoint(
        lambda: Channel((ip, port), int(division), stats, reuse_age), local_addr=local,
        family=family)
    return channel
