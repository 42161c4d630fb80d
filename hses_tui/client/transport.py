"""UDP endpoint of one controller port: local ports, request ids, answer matching, discard counting.

Every exchange (one robot command, or one whole file transfer) owns a request id (1..255,
PROTOCOL.md §10) on one local UDP port. The pair (local port, id) is the answer's only key, so a
late copy of an earlier answer must never find it reopened by a newer request (issue 9, §10 "Late
duplicate answers"):

- an id is given out again only after ``hold`` seconds unused (12 s by default: copies 0.1-10 s
  late were measured on real networks), least recently used first (``ids.IdBook``), whether its
  exchange was answered, timed out or abandoned;
- one port offers 255 ids per ``hold``; when they run short, the next port of a small pool takes
  over (the controller answers the source port that asked), and a port idle for a whole ``hold``
  is closed again. The pool is at most ``max_ports`` (64: 255 x 64 / 12 s = 1,360 requests/s);
- ``client.py`` checks that an answer's size and shape fit its request before accepting it.

Late, duplicate, foreign and malformed answers are counted in ``LinkStats``, never delivered.
"""

from __future__ import annotations

import collections
import ipaddress
import math
import socket
import struct
import sys
import time
from typing import Any, Callable

from hses_tui.protocol import AnswerPacket, Division, ProtocolError, decode_answer

from ._aio import asyncio
from .ids import DUPLICATE, LAST_ID, LATE, IdBook
from .link import LinkStats
from .waiter import Waiter

__all__ = ["Channel", "Exchange", "Port", "open_channel", "resolve", "HOLD_S", "MAX_PORTS", "LAST_ID"]

HOLD_S = 12.0
MAX_PORTS = 64
INBOX_LIMIT = 64
_RECV_SIZE = 65535  # the largest UDP payload: a longer datagram would be cut, not refused
# A timer may fire a hair before its time; a deadline this close counts as reached.
_TIMER_SLACK_S = 0.001
# A file transfer's next block is waited for in the reader callback itself (``Port._follow``)
# this long at most, and the callback gives the loop back after this much following: HOLD, the
# other port and the screen wait that long at most (PROTOCOL.md §9.3: one block, one ACK).
_FOLLOW_WAIT_S = 0.0005
_FOLLOW_BUDGET_S = 0.002
_FOLLOW_BACKOFF_MAX = 4096  # datagrams taken through the loop after a wait that saw nothing
# The reader callback's reads never block, whatever the socket's mode (a follow begun by a task,
# ``Port.follow_in_task``, leaves it blocking until the loop's turn comes); without the flag
# (Windows) no task begins a follow.
_DONTWAIT = getattr(socket, "MSG_DONTWAIT", 0)
_monotonic = time.monotonic


def _timeval(seconds: float) -> bytes:
    """SO_RCVTIMEO's value: a struct timeval, on Windows a DWORD of milliseconds."""
    micro = max(1, math.ceil(seconds * 1e6))  # zero would mean 'wait forever'
    if sys.platform == "win32":
        return struct.pack("<L", max(1, math.ceil(micro / 1000)))
    return struct.pack("@ll", *divmod(micro, 1_000_000))


class Exchange:
    """One request id in flight on one local port, and the answers that arrive for it."""

    __slots__ = ("channel", "request_id", "service", "handler", "on_abort", "_inbox", "_waiter",
                 "_closed")

    def __init__(self, port: "Port", request_id: int, service: int | None = None) -> None:
        self.channel = port  # the local port: what send() and the deadline timer go through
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
        """Send one datagram of this exchange (request, ACK or data block) from its own port."""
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
        port = self.channel
        waiter = Waiter(port.loop, port.loop.time() + timeout)
        self._waiter = waiter
        port.owner._watch(waiter.deadline)
        try:
            return await waiter
        finally:
            self._waiter = None

    def close(self, *, timed_out: bool = False, now: float = 0.0) -> None:
        """Release the id; it stays unused for ``hold`` and any answer still coming is discarded.
        ``now``: the caller's monotonic reading, if it has one (else read here)."""
        if not self._closed:
            self._closed = True
            port = self.channel
            request_id = self.request_id
            # The id is held until given back below: nobody else can be in flight on it.
            port.in_flight.pop(request_id, None)
            port.book.give_back(request_id, now or _monotonic(), timed_out)

    def __enter__(self) -> "Exchange":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(timed_out=exc_type is not None and issubclass(exc_type, TimeoutError))


class Port:
    """One local UDP socket of a channel: its 255 ids and the exchanges in flight on them.

    A non-blocking socket read from the event loop's reader callback, not an asyncio datagram
    transport: the callback reads, matches and resumes the waiting task in one pass of the loop
    (waiter.py; both show in benchmark 1). A loop without reader callbacks (Windows' proactor)
    gets a datagram transport on the same socket instead (``_attach``).
    """

    def __init__(self, owner: "Channel", sock: socket.socket) -> None:
        self.owner = owner
        self.sock = sock
        self.loop = owner.loop
        self.stats = owner.stats
        self.remote = owner.remote
        self.division = owner.division
        self.book = IdBook(owner.hold)
        self.in_flight: dict[int, Exchange] = {}
        self.closed = False
        # The lock-step transfer under way on this port (blocks._Transfer on a loop), followed
        # from the reader callback (``_follow``); after a wait that saw nothing, ``_skip``
        # datagrams come through the loop before the next wait, doubling up to a bound.
        self.follow: Any = None
        self._skip = 0
        self._backoff = 1
        self._wait_set = False  # SO_RCVTIMEO = _FOLLOW_WAIT_S (no effect while non-blocking)
        # While ``_follow`` runs (the socket blocking, with the wait): when its budget ends. The
        # task it resumes may read on until then (``follow_now``); 0 outside a follow.
        self._follow_end = 0.0
        self._in_task = False  # the follow under way was begun by a task (``follow_in_task``)
        # One timer for the progress checks of the transfers on this port, one after another
        # (a timer per small file was a call_later, a heap push and a cancel each: benchmark 4).
        self._watch: Any = None
        self._watch_at = math.inf
        self.missed = 0  # waits that saw nothing (tests look)
        self._sendto = sock.sendto
        self._detach: Callable[[], None] = sock.close

    # -- the socket side ------------------------------------------------------------------------
    def _on_readable(self) -> None:
        # Read as many datagrams as exchanges were waiting (a burst's answers in one pass), at
        # least one; a stray datagram beyond that waits for the next pass.
        budget = len(self.in_flight)
        recvfrom = self.sock.recvfrom
        while True:
            try:
                data, addr = recvfrom(_RECV_SIZE, _DONTWAIT)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                # An ICMP error on a connected path, or the socket going away: no request id, so
                # the waiting exchange simply times out, which is the honest outcome.
                return
            if self.follow is not None and not self._skip:
                # A transfer under way: its answer taken inside the follow already, so that the
                # task it resumes begins its next file there (client/followed.py).
                self._follow(data, addr)
                return
            self._dispatch(data, addr, True)
            budget -= 1
            if budget <= 0 or self.closed:
                break
        if self.follow is not None:
            if self._skip:
                self._skip -= 1
            else:
                self._follow()

    def _set_wait(self) -> bool:
        """The socket's receive timeout set to the follow's wait, once; False where it cannot be
        set: no following from then on (a wait could block the loop)."""
        try:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO, _timeval(_FOLLOW_WAIT_S))
        except OSError:
            self._skip = self._backoff = _FOLLOW_BACKOFF_MAX
            return False
        self._wait_set = True
        return True

    def _follow(self, data: bytes = b"", addr: Any = None) -> None:
        """A transfer is under way: its answer to what it just sent (the next block, or the ACK
        of its block) usually comes within tens of microseconds, so wait for it here, briefly,
        rather than in another pass of the event loop (the loop's pass per block was most of
        the asyncio client's lag behind a blocking loop: benchmark 4). The wait is a blocking
        ``recvfrom`` with a receive timeout, as on the blocking driver: one system call per
        datagram (a ``select`` before a non-blocking read cost more than the loop's pass). A
        small file's transfer that ends here resumes its task at once (waiter.py), whose next
        transfer is followed on.

        Bounded: at most ``_FOLLOW_WAIT_S`` per wait and ``_FOLLOW_BUDGET_S`` per callback, then
        the loop has its turn. A wait that sees nothing (a controller slower than that, or one
        that answers from this very loop: the in-process simulator) stops following for a
        number of datagrams that doubles each time, so a slow controller costs a wait now and
        then, never one per block. Every datagram is sorted as in ``_on_readable``; ``data``
        (from ``addr``): one the reader callback has read already, taken first."""
        sock = self.sock
        if not self._wait_set and not self._set_wait():
            if addr is not None:
                self._dispatch(data, addr, True)
            return
        recvfrom = sock.recvfrom
        sort = self._sort
        self._follow_end = _monotonic() + _FOLLOW_BUDGET_S
        sock.setblocking(True)
        try:
            if addr is not None:
                self._dispatch(data, addr, True)
            while True:
                transfer = self.follow
                if (transfer is None or self.closed or transfer.outcome._state  # done
                        or _monotonic() >= self._follow_end):  # follow_now may have ended it
                    return
                try:
                    data, addr = recvfrom(_RECV_SIZE)
                except (BlockingIOError, TimeoutError):  # nothing within the wait
                    self._saw_nothing()
                    return
                except InterruptedError:
                    continue
                except OSError:  # as in _on_readable: the exchange times out if it must
                    return
                self._backoff = 1
                found = sort(data, addr)
                if found is not None:
                    if found[0] is transfer.exchange:
                        transfer._on_answer(found[1])  # its handler, without the exchange's hop
                    else:
                        found[0]._deliver(found[1], True)
        finally:
            self._follow_end = 0.0
            self._in_task = False  # a task's follow, if one was under way, ended with this one
            if not self.closed:
                sock.setblocking(False)  # the loop's reads never block

    def follow_now(self, transfer: Any) -> None:
        """``_follow`` from the task: a transfer begun by the task that ``_follow`` resumed (the
        next small file, its request just sent) reads its answers here, in that task, for what
        is left of ``_follow``'s budget: the file is done with no wait on its outcome, no
        wake-up of the task and no loop pass (benchmark 4: a small job file is one block, and
        the task's wake-up per file was most of what the asyncio client ran beyond the blocking
        driver). Outside ``_follow`` (the socket not blocking) it does nothing. Every datagram is
        sorted as in ``_on_readable``; a wait that sees nothing ends the follow (the task then
        awaits the outcome, and ``_follow`` gives the loop its turn)."""
        end = self._follow_end
        if not end or transfer is not self.follow:
            return
        recvfrom = self.sock.recvfrom
        sort = self._sort
        outcome = transfer.outcome
        exchange = transfer.exchange
        on_answer = transfer._on_answer  # the exchange's handler while it is followed
        while not outcome._state and not self.closed:  # the Waiter's state: no call per datagram
            if _monotonic() >= end:
                return
            try:
                data, addr = recvfrom(_RECV_SIZE)
            except (BlockingIOError, TimeoutError):
                self._saw_nothing()
                self._follow_end = 0.0
                return
            except InterruptedError:
                continue
            except OSError:
                return
            self._backoff = 1
            found = sort(data, addr)
            if found is not None:  # sorted as every datagram; our own answer with no hop
                if found[0] is exchange:
                    on_answer(found[1])
                else:
                    found[0]._deliver(found[1], True)

    def follow_in_task(self) -> bool:
        """Begin a follow from the task (none under way): a small file begun by a task that no
        follow resumed (the first of a run, or one after the task awaited something else) then
        reads its answers in the task as the files after it do (client/followed.py), rather than
        awaiting them through a pass of the loop. The same wait, budget and back-off as
        ``_follow``. It ends at the loop's next turn (``_end_follow_in_task``, queued now: it
        runs only once the task has yielded), or with a ``_follow`` that begins before that; the
        reader callback's reads never block meanwhile (``_DONTWAIT``). False when it cannot be
        begun (backing off, no receive timeout, no ``MSG_DONTWAIT``, closed)."""
        if self._follow_end or self._skip or not _DONTWAIT or self.closed:
            return False
        sock = self.sock
        if not self._wait_set and not self._set_wait():
            return False
        self._follow_end = _monotonic() + _FOLLOW_BUDGET_S
        self._in_task = True
        sock.setblocking(True)
        self.loop.call_soon(self._end_follow_in_task)
        return True

    def _end_follow_in_task(self) -> None:
        """The loop's turn has come (the task that began a follow has yielded): that follow is
        over, and the socket is the loop's, non-blocking, again."""
        if self._in_task:
            self._in_task = False
            self._follow_end = 0.0
            if not self.closed:
                self.sock.setblocking(False)

    def read_followed(self) -> "tuple[bytes, Any] | None":
        """One datagram as it came (data, source), for a file begun by the task that ``_follow``
        resumed (client/followed.py): one ``recvfrom`` with the follow's wait, unsorted (the caller
        sorts it). None outside ``_follow``, once its budget is spent, when nothing came within
        the wait (the follow then ends and backs off, as in ``follow_now``) or the read failed:
        the caller's general transfer takes it from there."""
        end = self._follow_end
        if not end or self.closed or _monotonic() >= end:
            return None
        try:
            found = self.sock.recvfrom(_RECV_SIZE)
        except (BlockingIOError, TimeoutError):
            self._saw_nothing()
            self._follow_end = 0.0
            return None
        except OSError:  # as in _on_readable: the exchange times out if it must
            return None
        self._backoff = 1
        return found

    def _saw_nothing(self) -> None:
        """A follow's wait saw nothing: the next datagrams come through the loop (doubling)."""
        self.missed += 1
        self._skip = self._backoff
        self._backoff = min(self._backoff * 2, _FOLLOW_BACKOFF_MAX)

    def watch(self, within: float) -> None:
        """Have the progress of the transfer under way (``follow``) looked at ``within`` seconds
        from now at the latest: the port's timer is kept if it is due by then (a look that
        comes early finds nothing due and says when to look again: ``_Transfer._look``)."""
        at = _monotonic() + within
        if self._watch is not None:
            if self._watch_at <= at:
                return
            self._watch.cancel()
        self._watch = self.loop.call_later(within, self._on_watch)
        self._watch_at = at

    def _on_watch(self) -> None:
        """The watch timer: look at the transfer under way, if any, and come back when its next
        look is due; with none under way the timer is dropped."""
        self._watch = None
        self._watch_at = math.inf
        transfer = self.follow
        if transfer is None or self.closed or transfer.outcome.done():
            return
        now = _monotonic()
        at = transfer._look(now)
        if not transfer.outcome.done() and self.follow is transfer:
            self.watch(max(at - now, 0.0))

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        """Take one datagram as if it came from the socket (answers resume tasks via the loop)."""
        self._dispatch(data, addr, False)

    def _dispatch(self, data: bytes, addr: tuple, now: bool) -> None:
        """Sort one datagram (``_sort``); an answer goes to its exchange."""
        found = self._sort(data, addr)
        if found is not None:
            found[0]._deliver(found[1], now)

    def _sort(self, data: bytes, addr: tuple) -> "tuple[Exchange, AnswerPacket] | None":
        """The exchange in flight that ``data`` answers, with the answer; None for anything
        else, counted (foreign: another source, division or command; malformed; late;
        duplicate). Every datagram of every driver is sorted here."""
        remote = self.remote
        if addr[1] != remote[1] or addr[0] != remote[0]:
            self.stats.discarded_foreign += 1
            return None
        try:
            answer = decode_answer(data)
        except ProtocolError:
            self.stats.discarded_malformed += 1
            return None
        if answer.division != self.division:
            self.stats.discarded_foreign += 1
            return None
        exchange = self.in_flight.get(answer.request_id)
        if exchange is not None:
            service = exchange.service
            if service is not None and answer.service != service:
                self.stats.discarded_foreign += 1  # right id, wrong command: not our answer
                return None
            return exchange, answer
        stats = self.stats
        kind = self.book.classify(answer.request_id)
        if kind is LATE:
            stats.discarded_late += 1
        elif kind is DUPLICATE:
            stats.discarded_duplicate += 1
        else:
            stats.discarded_foreign += 1
        return None

    # -- ids ------------------------------------------------------------------------------------
    def open(self, request_id: int, service: int | None, now: float = 0.0) -> Exchange:
        """An exchange on ``request_id`` (just taken from the book at ``now``), in flight."""
        exchange = Exchange(self, request_id, None if service is None else service | 0x80)
        self.in_flight[request_id] = exchange
        return exchange

    def send(self, datagram: bytes) -> None:
        """Send one datagram now. OSError (BlockingIOError when the send buffer is full) means
        it was not sent; nothing is queued to go out later."""
        if self.closed:
            raise ConnectionError("the client is closed")
        self._sendto(datagram, self.remote)
        self.stats.sent += 1
        on_send = self.owner.on_send
        if on_send is not None:
            on_send(datagram)

    @property
    def sockname(self) -> tuple:
        return self.sock.getsockname()

    def close(self, error: BaseException | None = None) -> None:
        if self.closed:
            return
        self.closed = True
        self._detach()
        if self._watch is not None:
            self._watch.cancel()
            self._watch = None
        for exchange in list(self.in_flight.values()):
            error = error or ConnectionError("the client was closed")
            waiter = exchange._waiter
            if waiter is not None and not waiter.done():
                waiter.set_exception(error)
            if exchange.on_abort is not None:
                exchange.on_abort(error)


class Channel:
    """One controller port: a small pool of local ports shared by every exchange on it, and one
    deadline timer for all of them (instead of a timer per request: benchmark 1)."""

    def __init__(self, remote: tuple[str, int], family: int, local: tuple, division: int,
                 stats: LinkStats, hold: float = HOLD_S, max_ports: int = MAX_PORTS) -> None:
        self.remote = remote
        self.family = family
        self.local = local
        self.division = division
        self.stats = stats
        self.hold = hold
        self.max_ports = max_ports
        self.loop = self._event_loop()
        self.ports: list[Port] = []  # in the order they take turns
        self._current = 0
        self._timer: asyncio.TimerHandle | None = None
        self._timer_at: float | None = None
        self.closed = False
        self.on_send: Callable[[bytes], None] | None = None
        self._can_grow_now = True  # False where the loop has no reader callbacks (see _attach)

    def _event_loop(self) -> Any:
        """The loop whose timers and reader callbacks drive this channel (the blocking driver's is
        a small clock of its own: client/blocking.py)."""
        return asyncio.get_running_loop()

    # -- exchanges ------------------------------------------------------------------------------
    def try_open_exchange(self, service: int | None = None, now: float = 0.0) -> Exchange | None:
        """A request id on one of the ports, registered for ``service`` (only answers carrying
        ``service | 0x80`` are delivered); None when every id of every port is too fresh and no
        port can be added now. ``now``: the caller's monotonic reading, if it has one."""
        port = self.ports[self._current]
        now = now or _monotonic()
        request_id = port.book.take(now)
        if request_id is None:
            port = self._turn(now)
            if port is None:
                return None
            request_id = port.book.take(now)
        return port.open(request_id, service, now)

    async def open_exchange(self, service: int | None = None) -> Exchange:
        """``try_open_exchange``, waiting for a port to open or an id to age when needed."""
        while True:
            if self.closed:
                raise ConnectionError("the client is closed")
            exchange = self.try_open_exchange(service)
            if exchange is not None:
                return exchange
            if not self._can_grow_now and len(self.ports) < self.max_ports:
                await self._add_port()
                continue
            # Every port of a full pool is busy: a rate limit (255 x max_ports ids per hold).
            ready = min(port.book.ready_at() for port in self.ports)
            await asyncio.sleep(max(ready - time.monotonic(), 0.001))

    def _turn(self, now: float) -> Port | None:
        """The current port has no id ready: the next in turn (the one left longest ago) if it
        has, else a new port, else any port with an id ready, else None."""
        ports = self.ports
        following = (self._current + 1) % len(ports)
        port = ports[following]
        if port.book.ready_at() <= now:
            self._current = following
            return port
        if len(ports) < self.max_ports and self._can_grow_now:
            try:
                port = self._new_port()
            except OSError:  # out of descriptors: make do with the ports there are
                port = None
            if port is not None:
                self._current += 1
                ports.insert(self._current, port)
                return port
        for i, port in enumerate(ports):  # rare: the pool is full
            if port.book.ready_at() <= now:
                self._current = i
                return port
        return None

    # -- ports ----------------------------------------------------------------------------------
    def _socket(self) -> socket.socket:
        sock = socket.socket(self.family, socket.SOCK_DGRAM)
        try:
            sock.setblocking(False)
            sock.bind(self.local)
        except BaseException:
            sock.close()
            raise
        return sock

    def _new_port(self) -> Port | None:
        """A new port hooked to the loop's reader callback; None where the loop has none
        (``_add_port`` then does it asynchronously). OSError if the OS refuses a socket."""
        sock = self._socket()
        port = Port(self, sock)
        fd = sock.fileno()
        try:
            self.loop.add_reader(fd, port._on_readable)
        except NotImplementedError:
            sock.close()
            self._can_grow_now = False
            return None

        def detach() -> None:
            self.loop.remove_reader(fd)
            sock.close()

        port._detach = detach
        return port

    async def _add_port(self) -> None:
        """A new port where the loop has no reader callbacks: a datagram transport (Windows)."""
        port = Port(self, self._socket())
        try:
            transport, _ = await self.loop.create_datagram_endpoint(lambda: _Forwarder(port),
                                                                    sock=port.sock)
        except BaseException:
            port.sock.close()
            raise
        port._sendto = transport.sendto
        port._detach = transport.close
        if self.ports:
            self._current += 1
        self.ports.insert(self._current, port)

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
        for port in self.ports:
            for exchange in list(port.in_flight.values()):
                waiter = exchange._waiter
                if waiter is None or waiter.done():
                    continue
                if waiter.deadline <= now:
                    waiter.set_exception(TimeoutError())
                elif earliest is None or waiter.deadline < earliest:
                    earliest = waiter.deadline
        if earliest is not None and not self.closed:
            self._watch(earliest)
        if len(self.ports) > 1:
            self._close_idle_ports()

    def _close_idle_ports(self) -> None:
        """Ports idle for a whole hold are closed (traffic slowed down; runs with the timer,
        not per request). A late copy sent to a closed port is refused by the OS, never misread,
        and a new port that happens to get its number only takes ids a hold after."""
        now = time.monotonic()
        current = self.ports[self._current]
        keep = [p for p in self.ports if p is current or p.book.idle_since(now) <= self.hold]
        if len(keep) < len(self.ports):
            for port in self.ports:
                if port not in keep:
                    port.close()
            self.ports = keep
            self._current = keep.index(current)

    # -- what tests, the soak and the fault matrix look at --------------------------------------
    @property
    def _in_flight(self) -> dict[int, Exchange]:
        """Every exchange in flight, by request id (ids may repeat across ports: the last wins)."""
        return {rid: ex for port in self.ports for rid, ex in port.in_flight.items()}

    @property
    def sockname(self) -> tuple:
        """The local address the next exchange will most likely be sent from."""
        return self.ports[self._current].sockname

    @property
    def current(self) -> Port:
        return self.ports[self._current]

    def upcoming(self, n: int) -> list[int]:
        """The ids the current port would give out next (the fault matrix's forger avoids them)."""
        return self.ports[self._current].book.upcoming(n)

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        """A datagram as if the current port had received it."""
        self.ports[self._current].datagram_received(data, addr)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self._timer is not None:
            self._timer.cancel()
            self._timer = self._timer_at = None
        for port in self.ports:
            port.close()


async def resolve(host: str, port: int) -> tuple[str, int, int]:
    """(ip, port, family) of ``host``; raises OSError with the resolver's reason."""
    loop = asyncio.get_running_loop()
    infos = await loop.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    family, _, _, _, sockaddr = infos[0]
    return sockaddr[0], sockaddr[1], family


async def open_channel(host: str, port: int, division: Division | int, stats: LinkStats,
                       hold: float = HOLD_S, max_ports: int = MAX_PORTS) -> Channel:
    """A channel with its first unconnected UDP socket (more are opened as ids run short).

    Unconnected so that datagrams from other addresses reach us and are counted as foreign
    instead of vanishing in the kernel. Bound to loopback when the controller is on loopback.
    """
    if max_ports < 1 or hold < 0 or math.isnan(hold):
        raise ValueError("max_ports must be >= 1 and hold >= 0")
    ip, port, family = await resolve(host, port)
    loopback = ipaddress.ip_address(ip.split("%")[0]).is_loopback
    if family == socket.AF_INET6:
        local = ("::1" if loopback else "::", 0)
    else:
        local = ("127.0.0.1" if loopback else "0.0.0.0", 0)
    channel = Channel((ip, port), family, local, int(division), stats, hold, max_ports)
    first = channel._new_port()
    if first is not None:
        channel.ports.append(first)
    else:
        await channel._add_port()
    return channel


class _Forwarder:
    """The datagram transport's side of a port, where the loop has no reader callbacks (an
    asyncio.DatagramProtocol by its methods: the base class would import asyncio, _aio.py)."""

    def __init__(self, port: Port) -> None:
        self.port = port

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        self.port._dispatch(data, addr, True)  # called by the loop, never inside a task

    def error_received(self, exc: Exception) -> None:
        pass  # as in _on_readable: no request id, the exchange times out

    def connection_lost(self, exc: Exception | None) -> None:
        self.port.closed = True

    def connection_made(self, transport) -> None:
        pass

    def pause_writing(self) -> None:
        pass

    def resume_writing(self) -> None:
        pass
