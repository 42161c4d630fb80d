"""BlockingClient: the same client on blocking sockets, for the CLI, scripts and worker threads.

An asyncio round trip pays the event loop's passes (``_run_once``, the selector, a handle) on top
of the socket calls: more CPU than the whole request of a plain ``sendto``/``recv`` loop
(bench/RESULTS.md, benchmark 1). Here the socket is read with a blocking ``recv`` that has a
deadline, and nothing else changes:

- ``BlockingClient`` is an ``HSESClient``: ``execute`` and every convenience on top of it are the
  same code, so permissions are checked before sending, only reads are retried, a write that gets
  no answer is OutcomeUnknown and never resent, and the answer-fit check applies;
- its channel is ``transport.Channel``'s, with ports and exchanges that block instead of waiting
  on the loop: ids come from the same ``ids.IdBook`` (held ``id_reuse_age`` after use, ports
  rotated when they run short) and every datagram is sorted by the same ``Port._sort`` (late,
  duplicate, foreign and malformed answers are counted, never delivered);
- a request is a plain function (``execute`` returns a ``_Call``, made when ``run`` or ``await``
  takes it): the rules are the client's functions (``_admit``, ``_send``, ``_refit``,
  ``_settle``, ``_unanswered``), the waits block on the exchange's socket until its deadline,
  and no coroutine is made per request; ``gather`` sends up to ``max_in_flight`` at once and
  takes their answers in turn. A caller that drives coroutines itself (``bursts`` set: the
  tests that compare both paths) gets ``HSESClient.execute``, whose waits yield a marker.

    with BlockingClient(ClientConfig("192.168.10.31")) as client:
        status = run(client.read_status())
        values = run(client.read_range("D", 0, 100))

File transfers are ``files.py`` and ``blocks.py``: a download, read or upload is a plain function
too (``files.*_now``, ``_Transfer.run_now``: the transfer reads the file port itself, with the
progress check as the reads' deadline); a list, delete or CMOS backup is the coroutine, whose
outcome ``run`` waits for on a small clock (``_Clock``) while it reads the file port.
One client is used by one thread at a time (a worker thread may own one; it is not shared).
Nothing here imports asyncio (the package imports it when first used: ``_aio.py``).
"""

from __future__ import annotations

import collections
import heapq
import math
import socket
import time
from pathlib import Path
from typing import Any, Callable, Coroutine, Iterable

from hses_tui import protocol as P
from hses_tui.protocol import Division, Kind, Operation

from .client import HSESClient, _Garbled
from .transport import _RECV_SIZE, INBOX_LIMIT, Channel, Exchange, Port, _timeval
from .waiter import Waiter

__all__ = ["BlockingClient", "run"]

_monotonic = time.monotonic
_perf_counter = time.perf_counter
# perf_counter times a round trip (client.py's _send); on Linux and macOS it is the monotonic
# clock itself, so one reading after an answer serves both (on Windows' Python 3.11 monotonic
# ticks every 15.6 ms: there the round trip has its own reading).
_SAME_CLOCK = (time.get_clock_info("perf_counter").implementation
               == time.get_clock_info("monotonic").implementation)
_SLACK_S = 0.005
# A port unread for longer (or a tenth of the hold, if less) is drained before it sends.
_DRAIN_AFTER_S = 0.5
_LONGEST_WAIT_S = 3600.0  # one recv at most this long (a deadline may be 'never')
# recv flag for a look without blocking; Windows has none (a 1 ms timeout there).
_DONTWAIT = getattr(socket, "MSG_DONTWAIT", 0)


class _Answer:
    """What a waiting exchange yields to its driver: 'block until my answer or my deadline'."""

    __slots__ = ("exchange", "deadline")

    def __init__(self, exchange: "_BlockingExchange", deadline: float) -> None:
        self.exchange = exchange
        self.deadline = deadline

    def __await__(self):
        return (yield self)

    def wait(self) -> Any:
        """Block on the exchange's socket; its answer, or TimeoutError at the deadline."""
        return self.exchange.channel.wait(self.exchange, self.deadline)


class _Call(tuple):
    """A blocking call not made yet, (function, argument), as an awaitable: what the blocking
    driver's ``execute`` and ``gather`` (and the read conveniences on them) return. Like a
    coroutine it does nothing until it is awaited or given to ``run`` (a test may make it on one
    thread and run it on another); then it blocks and returns, with no coroutine per request
    (bench 1). A tuple: made in one ``tuple.__new__``, no ``__init__`` to run."""

    __slots__ = ()

    def __await__(self):
        return self[0](self[1])
        yield  # unreachable: makes __await__ a generator that returns at once

    def close(self) -> None:
        """What a coroutine never awaited offers (nothing was started, nothing to release)."""


_call = tuple.__new__


_RETRY = object()  # an attempt of a read ended without a value: the next attempt may go
_READ = Kind.READ


class _BlockingExchange(Exchange):
    __slots__ = ()

    def _deliver(self, answer, now: bool = False) -> None:
        # Nobody waits on a Waiter here: an answer goes to the handler (a file transfer's
        # blocks) or the inbox, which the blocking wait reads.
        if self.handler is not None:
            self.handler(answer)
            return
        inbox = self._inbox
        if inbox is None:
            self._inbox = collections.deque((answer,))
        elif len(inbox) < INBOX_LIMIT:
            inbox.append(answer)
        else:
            self.channel.stats.discarded_duplicate += 1

    async def receive(self, timeout: float):
        inbox = self._inbox
        if inbox:
            return inbox.popleft()
        port = self.channel
        if port.owner.bursts:  # gather() interleaves several requests: let it choose the wait
            return await _Answer(self, _monotonic() + timeout)
        return port.wait(self, _monotonic() + timeout)


class _BlockingPort(Port):
    """A port read by blocking ``recv`` calls with a deadline instead of a reader callback.

    The deadline is the socket's SO_RCVTIMEO, set only when it must change: a request then costs
    a ``sendto`` and a ``recvfrom`` (``settimeout`` adds an ioctl and a ``poll`` before each
    call: a fifth of a round trip's CPU here)."""

    def __init__(self, owner: "Channel", sock: socket.socket) -> None:
        super().__init__(owner, sock)
        self._armed = -1.0  # the receive timeout set on the socket (seconds), -1: none yet
        self._read_at = _monotonic()  # everything that arrived before this has been read
        # A copy still unread when its id goes out again is at least (hold - this) late: 11.5 s
        # of the default 12 s hold (PROTOCOL.md §10 measured 0.1-10 s). Without a hold there is
        # no defence to keep (the benchmarks' full speed).
        hold = owner.hold
        self._drain_after = min(_DRAIN_AFTER_S, hold / 10) if hold > 0 else math.inf

    def open(self, request_id: int, service: int | None, now: float = 0.0) -> Exchange:
        # Nobody reads a blocking socket between two waits. A late copy that arrived meanwhile
        # still lies in it, and after ``hold`` its id may be handed out again: read and count
        # what is there before the id goes out (an asyncio port reads all the time).
        if (now or _monotonic()) - self._read_at > self._drain_after:
            self.drain()
        exchange = _BlockingExchange(self, request_id, None if service is None else service | 0x80)
        self.in_flight[request_id] = exchange
        return exchange

    def drain(self) -> None:
        """Read and sort (count) every datagram waiting in the socket, without blocking."""
        self._read_at = _monotonic()
        if not _DONTWAIT:
            self._arm(0.001)
        recvfrom = self.sock.recvfrom
        while not self.closed:
            try:
                data, addr = recvfrom(_RECV_SIZE, _DONTWAIT)
            except InterruptedError:
                continue
            except OSError:  # nothing left (BlockingIOError, TimeoutError), or an ICMP error
                return
            self._dispatch(data, addr, False)

    def _arm(self, seconds: float) -> None:
        """Set the socket's receive timeout: ``seconds``, ``_LONGEST_WAIT_S`` at most (a longer
        deadline is waited for in turns of that, the socket left as it is)."""
        if seconds > _LONGEST_WAIT_S:
            if self._armed == _LONGEST_WAIT_S:
                return
            seconds = _LONGEST_WAIT_S
        try:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO, _timeval(seconds))
        except OSError:  # no SO_RCVTIMEO here: Python's own timeout (poll before each call)
            self.sock.settimeout(seconds)
        self._armed = seconds

    def wait(self, exchange: Exchange, deadline: float):
        """Read this port until ``exchange`` has an answer (others' answers go to their
        exchanges, strays are counted by ``_sort``); TimeoutError once ``deadline`` has passed
        with nothing left to read."""
        interrupt = self.owner.interrupt
        while True:
            inbox = exchange._inbox
            if inbox:
                return inbox.popleft()
            if interrupt is not None:
                interrupt()  # may raise: the wait ends there (its exchange is closed by its caller)
            found = self._next(deadline)
            if found:
                if found[0] is exchange and exchange.handler is None:
                    return found[1]  # its own answer, nothing before it: no inbox on the way
                found[0]._deliver(found[1])
            elif found is False:
                raise TimeoutError()

    def receive_one(self, deadline: float) -> bool:
        """Read and sort one datagram (to its exchange's inbox or handler, or counted); False
        when ``deadline`` has passed with nothing left to read."""
        interrupt = self.owner.interrupt
        if interrupt is not None:
            interrupt()  # may raise: a transfer ends there (the CLI's deferred Ctrl-C)
        found = self._next(deadline)
        if found:
            found[0]._deliver(found[1])
        return found is not False

    def read_once(self, seconds: float, now: float) -> "tuple[bytes, Any] | None":
        """One datagram as it came (data, source), waited for ``seconds`` from ``now`` at most: one
        ``recvfrom``, unsorted (the caller sorts it); None when nothing came or the read failed
        (a timeout, a signal, an ICMP error, the port closed): the caller's general path reads
        on (``_next``). A one-block transfer's fast path (client/oneblock.py)."""
        if not 0.0 <= self._armed - seconds <= _SLACK_S:
            self._arm(seconds + _SLACK_S / 2)
        self._read_at = now
        try:
            return self.sock.recvfrom(_RECV_SIZE)
        except OSError:
            return None

    def _next(self, deadline: float):
        """The next datagram, sorted (``Port._sort``: an (exchange, answer) pair, or None for a
        stray, counted); False when ``deadline`` has passed with nothing left to read."""
        recvfrom = self.sock.recvfrom
        while True:
            if self.closed:
                raise ConnectionError("the client was closed")
            now = self._read_at = _monotonic()
            left = deadline - now
            try:
                if left > 0:
                    # The socket's timeout is changed only when it is not within 5 ms past the
                    # deadline (no system call on the path of every request: bench 1).
                    if not 0.0 <= self._armed - left <= _SLACK_S:
                        self._arm(left + _SLACK_S / 2)
                    data, addr = recvfrom(_RECV_SIZE)
                else:
                    # After the deadline one last look without blocking: in a burst, an answer
                    # that arrived while another exchange was waited for is still in the socket.
                    if not _DONTWAIT and self._armed != 0.001:
                        self._arm(0.001)
                    data, addr = recvfrom(_RECV_SIZE, _DONTWAIT)
            except (TimeoutError, BlockingIOError):
                if left <= 0 or deadline <= _monotonic():
                    return False
                continue
            except InterruptedError:
                continue
            except OSError:
                # An ICMP error reported on the socket carries no request id: the exchange
                # simply goes on waiting until its deadline (as the asyncio port does).
                if deadline <= _monotonic():
                    return False
                continue
            return self._sort(data, addr)


class _Timer:
    __slots__ = ("when", "callback", "args", "cancelled")

    def __init__(self, when: float, callback, args: tuple) -> None:
        self.when, self.callback, self.args, self.cancelled = when, callback, args, False

    def cancel(self) -> None:
        self.cancelled = True


class _Clock:
    """What a file transfer (``blocks._Transfer``) asks of its event loop, on a blocking channel:
    ``call_later`` timers (its progress check: repeats, the stall limit), fired by ``drive`` while
    it waits on the socket. The transfer itself, block by block, is the asyncio client's code."""

    def __init__(self, channel: "_BlockingChannel") -> None:
        self.channel = channel
        self._timers: list[tuple[float, int, _Timer]] = []
        self._count = 0

    def time(self) -> float:
        return _monotonic()

    def call_later(self, delay: float, callback, *args, context=None) -> _Timer:
        timer = _Timer(_monotonic() + delay, callback, args)
        self._count += 1
        heapq.heappush(self._timers, (timer.when, self._count, timer))
        return timer

    def call_soon(self, callback, *args, context=None) -> None:
        callback(*args)  # a Waiter's done-callbacks: nobody registers one here

    def call_exception_handler(self, context: dict) -> None:
        raise context.get("exception") or RuntimeError(context.get("message"))

    def _next(self) -> float:
        timers = self._timers
        while timers and timers[0][2].cancelled:
            heapq.heappop(timers)
        return timers[0][0] if timers else math.inf

    def drive(self, outcome) -> None:
        """Block until ``outcome`` (a transfer's Waiter) is done: read the channel's busy port,
        fire the timers that are due."""
        port = None  # the port the transfer's exchange is on (looked up again when it is done)
        while not outcome.done():
            when = self._next()
            if when <= _monotonic():
                timer = heapq.heappop(self._timers)[2]
                timer.callback(*timer.args)
                continue
            if port is None or not port.in_flight:
                port = next((p for p in self.channel.ports if p.in_flight), None)
            if port is not None:
                port.receive_one(when)
            elif when < math.inf:
                time.sleep(max(0.0, when - _monotonic()))
            else:
                raise RuntimeError("a transfer waits for nothing: no exchange and no timer")


class _BlockingChannel(Channel):
    """``transport.Channel`` (ids, port rotation, idle ports closed) without an event loop."""

    def __init__(self, remote: tuple[str, int], family: int, local: tuple, division: int,
                 stats, hold: float, max_ports: int) -> None:
        super().__init__(remote, family, local, division, stats, hold, max_ports)
        self.bursts = 0  # > 0: execute is the coroutine, its waits yield to their driver
        # Called before each datagram a request's wait reads; it may raise to end the wait (a
        # poll thread's stop: a datagram sent to the port wakes a blocked recvfrom).
        self.interrupt: Callable[[], None] | None = None

    def _event_loop(self) -> "_Clock":
        return _Clock(self)  # no event loop: file transfers' timers (Port copies it)

    def _socket(self) -> socket.socket:
        sock = socket.socket(self.family, socket.SOCK_DGRAM)
        try:
            sock.bind(self.local)
        except BaseException:
            sock.close()
            raise
        return sock

    def _new_port(self) -> Port:
        return _BlockingPort(self, self._socket())

    def _turn(self, now: float) -> Port | None:
        # The asyncio channel closes idle ports from its deadline timer; this one has none, so
        # it looks when it turns to the next port (every 255 requests at most).
        port = super()._turn(now)
        if len(self.ports) > 1:
            self._close_idle_ports()
        return port

    def open_now(self, service: int | None = None) -> Exchange:
        """``try_open_exchange``, sleeping until an id has aged when every one is too fresh."""
        while True:
            if self.closed:
                raise ConnectionError("the client is closed")
            exchange = self.try_open_exchange(service)
            if exchange is not None:
                return exchange
            # Every id of every port is too fresh: the rate limit (255 x max_ports per hold).
            ready = min(port.book.ready_at() for port in self.ports)
            time.sleep(max(ready - _monotonic(), 0.001))

    async def open_exchange(self, service: int | None = None) -> Exchange:
        return self.open_now(service)

    def _watch(self, deadline: float) -> None:  # no timer: deadlines are the recv timeouts
        pass

    def drain(self) -> None:
        for port in self.ports:
            port.drain()


def _open_channel(host: str, port: int, division: int, stats, hold: float,
                  max_ports: int) -> _BlockingChannel:
    """As ``transport.open_channel``, resolving with the blocking resolver."""
    import ipaddress

    if max_ports < 1 or hold < 0 or hold != hold:
        raise ValueError("max_ports must be >= 1 and hold >= 0")
    # An ASCII name as bytes: a str is encoded with the "idna" codec first, whose import (with
    # stringprep and unicodedata) was 1-2 ms of `hses-tui status` (issue 14, start-up).
    name = host.encode("ascii") if host.isascii() else host
    family, _, _, _, sockaddr = socket.getaddrinfo(name, port, type=socket.SOCK_DGRAM)[0]
    ip = sockaddr[0]
    loopback = ipaddress.ip_address(ip.split("%")[0]).is_loopback
    if family == socket.AF_INET6:
        local = ("::1" if loopback else "::", 0)
    else:
        local = ("127.0.0.1" if loopback else "0.0.0.0", 0)
    channel = _BlockingChannel((ip, sockaddr[1]), family, local, int(division), stats, hold,
                               max_ports)
    channel.ports.append(channel._new_port())
    return channel


def run(coro: Coroutine) -> Any:
    """Run one of a BlockingClient's coroutines to its end, blocking; its result or its error."""
    if type(coro) is _Call:  # the plain-function path: no coroutine to drive
        return coro[0](coro[1])
    value: Any = None
    error: BaseException | None = None
    try:
        while True:
            if error is None:
                marker = coro.send(value)
            else:
                marker, error = coro.throw(error), None
            try:
                if type(marker) is _Answer:
                    value = marker.wait()
                elif type(marker) is Waiter and type(marker._loop) is _Clock:
                    marker._loop.drive(marker)  # a file transfer's outcome
                    value = None
                else:
                    raise RuntimeError(f"a BlockingClient coroutine awaited {marker!r}: only its "
                                       "own answers can be waited for without an event loop")
            except BaseException as exc:  # TimeoutError, or Ctrl-C while blocked
                error = exc
    except StopIteration as done:
        return done.value
    finally:
        coro.close()


class _OneAtATime:
    """The blocking client's file lock. Its transfers run one after the other in one thread, so
    nothing ever waits on it; a transfer begun inside another is a bug, and said so. (The
    asyncio client's lock is an asyncio.Lock: asyncio would be imported for it, issue 14.)"""

    __slots__ = ("busy",)

    def __init__(self) -> None:
        self.busy = False

    async def __aenter__(self) -> None:
        if self.busy:
            raise RuntimeError("a file transfer is already under way on this client")
        self.busy = True

    async def __aexit__(self, *exc: object) -> None:
        self.busy = False


_FILES: Any = None  # client/files.py, imported by the first transfer (status needs none)


def _files() -> Any:
    global _FILES
    from . import files

    _FILES = files
    return files


_ONEBLOCK: Any = None  # client/oneblock.py: a file of one block without a progress callback


def _oneblock() -> Any:
    global _ONEBLOCK
    from . import oneblock

    _ONEBLOCK = oneblock
    return oneblock


class BlockingClient(HSESClient):
    """``HSESClient`` on blocking sockets; drive its coroutines with ``run()``."""

    @property
    def _file_lock(self) -> _OneAtATime:  # type: ignore[override]
        lock = self.__dict__.get("_file_lock_made")
        if lock is None:
            lock = self.__dict__["_file_lock_made"] = _OneAtATime()
        return lock

    # -- file transfers as plain functions (download, read, upload): no coroutine per file --------
    # A small job file is one block, so each file pays its whole set-up per round trip (bench 4):
    # the module is looked up once, the lock is its flag, and the transfer reads its port itself
    # (``files.*_now``, ``_Transfer.run_now``). The coroutines (list, delete, the CMOS backup) are
    # ``HSESClient``'s, under the same flag.
    # Without a progress callback (the backup, scripts) a file of one block, every small job
    # file, is one function (``oneblock``): its other cases go on as the general transfer.
    def read_file(self, name: str, progress: Any = None) -> Any:  # type: ignore[override]
        if progress is None:
            return _call(_Call, (self._one_transfer, ((_ONEBLOCK or _oneblock()).read_file,
                                                      (self, name))))
        return _call(_Call, (self._one_transfer, ((_FILES or _files()).read_file_now,
                                                  (self, name, progress))))

    def download(self, name: str, dest: Any, progress: Any = None,  # type: ignore[override]
                 overwrite: bool = False) -> Any:
        if progress is None:
            return _call(_Call, (self._one_transfer, ((_ONEBLOCK or _oneblock()).download,
                                                      (self, name, Path(dest), overwrite))))
        return _call(_Call, (self._one_transfer, ((_FILES or _files()).download_now,
                                                  (self, name, Path(dest), progress, overwrite))))

    def upload(self, local_path: Any, name: str | None = None,  # type: ignore[override]
               progress: Any = None) -> Any:
        return _call(_Call, (self._upload, (local_path, name, progress)))

    def _upload(self, args: tuple) -> str:
        local_path, name, progress = args
        path = local_path if isinstance(local_path, Path) else Path(local_path)
        if not self.permissions.writes:  # a write: permitted or refused before anything is read
            self.check_permitted(Kind.WRITE, f"upload {name or path.name}")
        if progress is None:
            return self._one_transfer(((_ONEBLOCK or _oneblock()).upload, (self, path, name)))
        return self._one_transfer(((_FILES or _files()).upload_now, (self, path, name, progress)))

    def _one_transfer(self, call: tuple) -> Any:
        function, args = call
        lock = self.__dict__.get("_file_lock_made") or self._file_lock
        if lock.busy:
            raise RuntimeError("a file transfer is already under way on this client")
        lock.busy = True
        try:
            return function(*args)
        finally:
            lock.busy = False

    async def open(self) -> "BlockingClient":
        """Create both ports' first sockets (nothing is sent). OSError if the host does not
        resolve."""
        config = self.config
        if self._robot is None:
            self._robot = _open_channel(config.host, config.robot_port, Division.ROBOT, self.stats,
                                        config.id_reuse_age, config.local_ports)
        if self._file is None:
            self._file = _open_channel(config.host, config.file_port, Division.FILE, self.stats,
                                       config.id_reuse_age, config.local_ports)
        return self

    def __enter__(self) -> "BlockingClient":
        return run(self.open())

    def __exit__(self, *exc: object) -> None:
        run(self.close())

    async def _pause(self, seconds: float) -> None:
        time.sleep(seconds)

    def drain(self) -> None:
        """Read and count what waits in the sockets (late copies, strays): the link counters are
        then up to date. Never delivers anything (no exchange is waiting)."""
        if self._robot is not None:
            self._robot.drain()

    # -- the plain-function path: one set of rules (HSESClient's), waits that block ------------
    def execute(self, op: Operation) -> Any:
        """``HSESClient.execute`` as a blocking call (``_Call``: ``run`` or ``await`` it). The
        decisions are the client's (``_admit``, ``_send``, ``_refit``, ``_settle``,
        ``_unanswered``); only the waits differ: they block on the socket, with no coroutine
        per request (bench 1). With ``bursts`` set (a caller driving coroutines itself), the
        coroutine, as before."""
        channel = self._robot
        if channel is not None and channel.bursts:
            return HSESClient.execute(self, op)
        return _call(_Call, (self._request, op))

    def _request(self, op: Operation, attempts: int = 0, first: int = 0) -> Any:
        """``op``'s attempts ``first`` .. ``attempts - 1`` (all it may have: ``_admit``), one
        after the other."""
        if not attempts:
            # _admit's answer for a read without its call (the path of every poll: bench 1); a
            # write or control command is checked there, and has one attempt.
            attempts = 1 + self.config.retries if op.kind is _READ else self._admit(op)
        channel = self._robot
        if channel is None:
            raise RuntimeError("the client is not open (use 'with client' or open())")
        timeout = self.config.timeout
        service = op.service
        for attempt in range(first, attempts):
            if attempt:
                self.stats.retries += 1
                run(self._pause(self.config.retry_delay))
            now = _monotonic()  # the id's take and the deadline: one reading
            exchange = channel.try_open_exchange(service, now) or channel.open_now(service)
            try:
                sent_at = self._send(op, exchange)
            except BaseException:
                exchange.close()
                raise
            value = self._conclude(op, exchange, sent_at, now + timeout, attempt == attempts - 1)
            if value is not _RETRY:
                return value
        raise self._unanswered(op, attempts)

    def _conclude(self, op: Operation, exchange: Exchange, sent_at: float, deadline: float,
                  last: bool) -> Any:
        """Wait for the answer of one attempt sent on ``exchange`` (until ``deadline``,
        monotonic) and say what it means: the value, _RETRY, or the error raised. The
        exchange is closed when this returns."""
        try:
            answer = exchange.channel.wait(exchange, deadline)
            if not answer.status:
                try:
                    value = op.result(answer)
                except P.ProtocolError as misfit:
                    answer, value = self._fitting_now(op, exchange, misfit,
                                                      sent_at + self.config.timeout)
                if not answer.status:
                    # One clock reading for the id's release, the link's last answer and, where
                    # perf_counter is the monotonic clock, the round trip.
                    now = _monotonic()
                    rtt = (now if _SAME_CLOCK else _perf_counter()) - sent_at
                    exchange.close(now=now)
                    self._link.answered(rtt, now)
                    return value
        except TimeoutError:
            exchange.close(timed_out=True)
            self._link.timed_out()
            return _RETRY
        except _Garbled as only:
            exchange.close(timed_out=True)  # a fitting answer may still be on its way
            self._link.answered(_perf_counter() - sent_at)
            answer, unfit = None, only.error  # already counted (as late)
        except BaseException:
            exchange.close()
            raise
        else:
            exchange.close()
            self._link.answered(_perf_counter() - sent_at)
            unfit = None
        self._settle(op, answer, unfit, last)
        return _RETRY

    def _fitting_now(self, op: Operation, exchange: Exchange, misfit: P.ProtocolError,
                     deadline: float) -> tuple[P.AnswerPacket, Any]:
        """``HSESClient._fitting`` (the answer-fit check) with a blocking wait."""
        port = exchange.channel
        while True:
            self.stats.discarded_late += 1
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                raise _Garbled(misfit)
            try:
                answer = port.wait(exchange, _monotonic() + remaining)
            except TimeoutError:
                raise _Garbled(misfit) from None
            try:
                return self._refit(op, answer)
            except P.ProtocolError as again:
                misfit = again

    def gather(self, ops: Iterable[Operation]) -> Any:
        return _call(_Call, (self._burst, ops))

    def _burst(self, ops: Iterable[Operation]) -> list[Any]:
        """Execute several operations, up to ``max_in_flight`` at once (a burst); results in
        order (a ``_Call``, as ``execute``'s). Each operation is sent when
        a slot is free (permissions first, as ``execute``), and its answer is waited for in
        turn while the others' answers are sorted into their exchanges; a read whose first
        attempt fails makes its further attempts one by one. The first error ends the others
        (their ids are released) and is raised."""
        channel = self._robot
        if channel is None:
            raise RuntimeError("the client is not open (use 'with client' or open())")
        config = self.config
        limit, timeout, retries = config.max_in_flight, config.timeout, config.retries
        conclude, request = self._conclude, self._request
        results: list[Any] = []  # the answers are taken in the order sent: results in order
        waiting: collections.deque = collections.deque()  # sent: (op, attempts, exchange, ...)
        try:
            for op in ops:
                if len(waiting) >= limit:
                    op1, attempts1, exchange1, sent_at1, deadline1 = waiting.popleft()
                    value = conclude(op1, exchange1, sent_at1, deadline1, attempts1 == 1)
                    results.append(request(op1, attempts1, 1) if value is _RETRY else value)
                attempts = 1 + retries if op.kind is _READ else self._admit(op)  # as _request
                now = _monotonic()
                exchange = (channel.try_open_exchange(op.service, now)
                            or channel.open_now(op.service))
                try:
                    sent_at = self._send(op, exchange)
                except BaseException:
                    exchange.close()
                    raise
                waiting.append((op, attempts, exchange, sent_at, now + timeout))
            while waiting:  # each first attempt concluded; the further ones if it needs them
                op1, attempts1, exchange1, sent_at1, deadline1 = waiting.popleft()
                value = conclude(op1, exchange1, sent_at1, deadline1, attempts1 == 1)
                results.append(request(op1, attempts1, 1) if value is _RETRY else value)
        finally:
            for entry in waiting:
                entry[2].close()  # the unfinished ones release their ids
        return results
