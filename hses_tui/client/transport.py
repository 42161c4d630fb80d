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
from .waiter import Waiter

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
_RECV_SIZE = 65535  # the largest UDP payload: a longer datagram would be cut, not refused
# A timer may fire a hair before its time; a deadline this close counts as reached.
_TIMER_SLACK_S = 0.001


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
        self._inbox: collections.deque[AnswerPacket] | None = None  # made when first needed
        self._waiter: Waiter | None = None
        self._closed = False

    def send(self, datagram: bytes) -> None:
        """Send one datagram of this exchange (request, ACK or data block)."""
        self.channel.send(datagram)

    def _deliver(self, answer: AnswerPacket, now: bool = False) -> None:
        if self.handler is not None:
            self.handler(answer)
            return
        waiter = self._waiter
        if waiter is not None and not waiter.done():
            waiter.set_result(answer, now)
            return
        inbox = self._inbox
        if inbox is None:
            inbox = self._inbox = collections.deque()
        if len(inbox) < INBOX_LIMIT:
            inbox.append(answer)
        else:
            self.channel.stats.discarded_duplicate += 1

    async def receive(self, timeout: float) -> AnswerPacket:
        """The next answer for this id; ``TimeoutError`` if none arrives within ``timeout``."""
        if self._inbox:
            return self._inbox.popleft()
        channel = self.channel
        waiter = Waiter(channel.loop, channel.loop.time() + timeout)
        self._waiter = waiter
        channel._watch(waiter.deadline)
        try:
            return await waiter
        finally:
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


class Channel:
    """The socket for one controller port, shared by every exchange on it.

    A non-blocking socket read from the event loop's reader callback, not an asyncio datagram
    transport: the callback reads, matches and resumes the waiting task in one pass of the loop
    (waiter.py), and one timer per channel enforces every exchange's deadline, instead of a timer
    per request (both show in benchmark 1). A loop without reader callbacks (Windows' proactor)
    gets a datagram transport on the same socket instead (``_attach``).
    """

    def __init__(self, sock: socket.socket, remote: tuple[str, int], division: int,
                 stats: LinkStats, reuse_age: float = REUSE_AGE_S) -> None:
        self.sock = sock
        self.remote = remote
        self.reuse_age = reuse_age
        self._released_at: dict[int, float] = {}
        self.division = division
        self.stats = stats
        self.loop = asyncio.get_running_loop()
        self._in_flight: dict[int, Exchange] = {}
        self._quarantine: dict[int, float] = {}
        self._recent: dict[int, None] = {}  # insertion-ordered: the oldest is first
        self._next_id = FIRST_ID
        self._timer: asyncio.TimerHandle | None = None
        self._timer_at: float | None = None
        self.closed = False
        self.on_send: Callable[[bytes], None] | None = None
        self._sendto = sock.sendto
        self._detach: Callable[[], None] = sock.close

    @property
    def sockname(self) -> tuple:
        """The local address this channel sends from."""
        return self.sock.getsockname()

    # -- the socket side ------------------------------------------------------------------------
    def _on_readable(self) -> None:
        # Read as many datagrams as exchanges were waiting (a burst's answers in one pass), at
        # least one; a stray datagram beyond that waits for the next pass.
        budget = len(self._in_flight)
        recvfrom = self.sock.recvfrom
        while True:
            try:
                data, addr = recvfrom(_RECV_SIZE)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                # An ICMP error on a connected path, or the socket going away: no request id, so
                # the waiting exchange simply times out, which is the honest outcome.
                return
            self._dispatch(data, addr, True)
            budget -= 1
            if budget <= 0 or self.closed:
                return

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        """Take one datagram as if it came from the socket (answers resume tasks via the loop)."""
        self._dispatch(data, addr, False)

    def _dispatch(self, data: bytes, addr: tuple, now: bool) -> None:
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
            exchange._deliver(answer, now)
        elif answer.request_id in self._quarantine:
            stats.discarded_late += 1
        elif answer.request_id in self._recent:
            stats.discarded_duplicate += 1
        else:
            stats.discarded_foreign += 1

    # -- deadlines ------------------------------------------------------------------------------
    def _watch(self, deadline: float) -> None:
        """Make sure the timer fires by ``deadline`` (usually it already does: no new timer)."""
        if self._timer_at is None or deadline < self._timer_at:
            if self._timer is not None:
                self._timer.cancel()
            self._timer = self.loop.call_at(deadline, self._on_timer)
            self._timer_at = deadline

    def _on_timer(self) -> None:
        self._timer = self._timer_at = None
        now = self.loop.time() + _TIMER_SLACK_S
        earliest: float | None = None
        for exchange in list(self._in_flight.values()):
            waiter = exchange._waiter
            if waiter is None or waiter.done():
                continue
            if waiter.deadline <= now:
                waiter.set_exception(TimeoutError())
            elif earliest is None or waiter.deadline < earliest:
                earliest = waiter.deadline
        if earliest is not None and not self.closed:
            self._watch(earliest)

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
        request_id = self._next_id
        released = self._released_at.get(request_id)
        if (request_id in self._in_flight or request_id in self._quarantine
                or released is not None and time.monotonic() - released < self.reuse_age):
            request_id, _ = self._allocate()  # the next id in turn is busy: look further
            if request_id is None:
                return None
        else:
            self._next_id = request_id % LAST_ID + 1  # the usual case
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
        request_id = exchange.request_id
        if self._in_flight.get(request_id) is exchange:
            del self._in_flight[request_id]
        now = self._released_at[request_id] = time.monotonic()
        if timed_out:
            self._quarantine.pop(request_id, None)
            self._quarantine[request_id] = now
            while len(self._quarantine) > QUARANTINE_MAX:
                del self._quarantine[next(iter(self._quarantine))]
        else:
            recent = self._recent
            recent.pop(request_id, None)
            recent[request_id] = None
            if len(recent) > RECENT_IDS:
                del recent[next(iter(recent))]

    def send(self, datagram: bytes) -> None:
        """Send one datagram now. OSError (BlockingIOError when the send buffer is full) means
        it was not sent; nothing is queued to go out later."""
        if self.closed:
            raise ConnectionError("the client is closed")
        self._sendto(datagram, self.remote)
        self.stats.sent += 1
        if self.on_send is not None:
            self.on_send(datagram)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self._timer is not None:
            self._timer.cancel()
            self._timer = self._timer_at = None
        self._detach()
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
    sock = socket.socket(family, socket.SOCK_DGRAM)
    try:
        sock.setblocking(False)
        sock.bind(local)
        channel = Channel(sock, (ip, port), int(division), stats, reuse_age)
        await _attach(channel)
        return channel
    except BaseException:
        sock.close()
        raise


async def _attach(channel: Channel) -> None:
    """Hook the channel's socket to the running loop: its reader callback, where the loop has one
    (every selector loop), else an asyncio datagram transport on the same socket (Windows'
    proactor loop has no ``add_reader``). Answers reach ``_dispatch`` the same way in both."""
    loop, sock = channel.loop, channel.sock
    fd = sock.fileno()
    try:
        loop.add_reader(fd, channel._on_readable)
    except NotImplementedError:
        transport, _ = await loop.create_datagram_endpoint(lambda: _Forwarder(channel), sock=sock)
        channel._sendto = transport.sendto
        channel._detach = transport.close
        return

    def detach() -> None:
        loop.remove_reader(fd)
        sock.close()

    channel._detach = detach


class _Forwarder(asyncio.DatagramProtocol):
    """The datagram transport's side of a channel, where the loop has no reader callbacks."""

    def __init__(self, channel: Channel) -> None:
        self.channel = channel

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        self.channel._dispatch(data, addr, True)  # called by the loop, never inside a task

    def error_received(self, exc: Exception) -> None:
        pass  # as in _on_readable: no request id, the exchange times out

    def connection_lost(self, exc: Exception | None) -> None:
        self.channel.closed = True
