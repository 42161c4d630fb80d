"""The session's poll loop on a worker thread, over the blocking driver (issue 14).

An asyncio round trip costs the event loop's passes per answer; a poll round has nothing else to
do while it waits, so here it blocks in ``recv`` (client/blocking.py). ``ThreadPoller`` is the
Poller (poller.py: the same rounds, essentials, alarms rule, failure updates, cadence, live
pause / interval / wake-up / register) with its rounds run on one thread that owns its own
``BlockingClient`` (one client per thread, never shared; the robot port only) and the registered reads run on it
unchanged: they are coroutines over the client API, which the blocking driver runs.

- **One hand-over per round.** A round's updates are collected on the thread and handed to the
  asyncio side in one ``loop.call_soon_threadsafe``, applied to the session in order; a link
  change is handed over at once with what came before it (the status bar shows it as it
  happens, issue 10 item 3; order kept).
- **Reads only.** The thread's client has writes and control off: a registered read that tried
  to write would get NotPermitted, nothing sent. The operator's actions (writes, control, HOLD,
  file transfers) stay on the session's own client, on the asyncio loop, exactly as before: HOLD
  is never queued behind a round of a silent controller, a write is sent once. Two sockets to
  one controller are fine for HSES: each local port has its own request ids (PROTOCOL.md §10).
- **Stopping is prompt.** Between rounds the thread waits on an Event (interval as timeout);
  in a request the channel's ``interrupt`` hook looks at the stop flag before every datagram
  its wait reads, and ``stop()`` sends one datagram to the thread's sockets to wake it: no wait
  of an interval or of a timeout. (The requests are the blocking driver's plain functions: a
  read awaited in a round blocks and returns, no coroutine per request.)

The registered reads run on the thread: they must not touch a UI (tui screens' reads that look
at widgets are for the asyncio poller; docs/ARCHITECTURE.md "session").
"""

from __future__ import annotations

import asyncio
import socket
import threading
from typing import Any, Callable

from hses_tui.client import Permissions
from hses_tui.client.blocking import BlockingClient, _Answer, _open_channel
from hses_tui.protocol import Division

from .clock import Clock
from .poller import Poller
from .updates import Detected, LinkChanged, Problem, Update
from .words import explain

__all__ = ["ThreadPoller", "PollClient"]


class _Stopped(BaseException):
    """The poller is stopping: the round ends where it is (a BaseException, so no read's
    ``except Exception`` turns it into a result)."""


class PollClient(BlockingClient):
    """The poll thread's client: robot-port reads only; its pause between two attempts ends at a
    stop. It has no file port: transfers are the session's own client's."""

    def __init__(self, config: Any, stop: threading.Event) -> None:
        super().__init__(config, permissions=Permissions(writes=False, control=False))
        self._stop = stop

    async def open(self) -> "PollClient":
        """The robot port's socket only (nothing is sent); OSError if the host does not resolve."""
        config = self.config
        if self._robot is None:
            self._robot = _open_channel(config.host, config.robot_port, Division.ROBOT, self.stats,
                                        config.id_reuse_age, config.local_ports)
        return self

    def _file_channel(self) -> Any:
        raise RuntimeError("the poll thread reads the robot port only: a file transfer is the "
                           "session's own client's")

    async def _pause(self, seconds: float) -> None:
        if self._stop.wait(seconds):
            raise _Stopped()


def _wait(marker: _Answer, stop: threading.Event) -> Any:
    """The blocking port's wait (one ``recvfrom`` with a deadline per datagram), looking at the
    stop flag after each datagram: ``stop()`` wakes it with one."""
    exchange = marker.exchange
    port, deadline = exchange.channel, marker.deadline
    while not exchange._inbox:  # made at the first answer
        if stop.is_set():
            raise _Stopped()
        if not port.receive_one(deadline):
            raise TimeoutError()
    return exchange._inbox.popleft()


def _drive(coro: Any, stop: threading.Event) -> Any:
    """``blocking.run`` for the poll thread: a round's requests are plain blocking calls (the
    channel's ``interrupt`` hook sees the stop); a marker yielded by a coroutine that waits is
    still waited for here, ending at a stop."""
    value: Any = None
    error: BaseException | None = None
    try:
        while True:
            if error is None:
                marker = coro.send(value)
            else:
                marker, error = coro.throw(error), None
            try:
                if type(marker) is not _Answer:
                    raise RuntimeError(f"a registered read awaited {marker!r}: on the poll thread "
                                       "only the robot port's answers can be waited for")
                value = _wait(marker, stop)
            except BaseException as exc:  # TimeoutError (retried by execute), _Stopped
                error = exc
    except StopIteration as done:
        return done.value
    finally:
        coro.close()


class ThreadPoller(Poller):
    """A Poller whose rounds run on a worker thread with its own ``PollClient`` (made from
    ``config``, opened and closed by the thread). ``deliver`` is called on the asyncio loop
    that awaits ``run()``. ``twin``: the session's own client, which gets the detected
    controller info (its S width and model are the same controller's)."""

    def __init__(self, config: Any, deliver: Callable[[Update], Any], clock: Clock,
                 interval: float = 0.5, twin: Any = None) -> None:
        super().__init__(None, self._collect, clock, interval)
        self.config = config
        self.twin = twin
        self._apply = deliver
        # The Poller's pause and wake-up, as thread-safe Events (same set / clear / is_set).
        self._running = threading.Event()
        self._running.set()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._batch: list[Update] = []
        self._loop: asyncio.AbstractEventLoop | None = None
        self.thread: threading.Thread | None = None

    # ------------------------------------------------------------------ the asyncio side
    async def run(self) -> None:
        """Poll on the thread until cancelled; returns once the thread has ended (never raises
        for a controller or network problem)."""
        if self.thread is not None:
            raise RuntimeError("this poller already runs")
        loop = self._loop = asyncio.get_running_loop()
        ended = loop.create_future()
        self.thread = threading.Thread(target=self._work, args=(ended,), daemon=True,
                                       name=f"poll {self.config.host}:{self.config.robot_port}")
        self.thread.start()
        try:
            await asyncio.shield(ended)
            # The thread ended by itself (its socket could not be made: a Problem says so):
            # like the asyncio poller, this returns only when cancelled.
            await loop.create_future()
        finally:
            self.stop()
            if not ended.done():
                await asyncio.shield(ended)  # the rest of one datagram's wait at most
            self.thread.join()

    def stop(self) -> None:
        """End the thread's work now: between rounds at once, in a request at the next datagram
        (one is sent to wake it)."""
        self._stop.set()
        self._wake.set()
        self._running.set()
        client = self.client
        channel = getattr(client, "_robot", None)
        for port in list(getattr(channel, "ports", ())):
            _poke(port)

    def _take(self, batch: list[Update]) -> None:
        """On the loop: one round's updates (or those up to a link change), in order."""
        if self._stop.is_set():
            return  # stopping: nobody may be listening any more
        twin = self.twin
        for update in batch:
            if type(update) is Detected and twin is not None and hasattr(twin, "info") \
                    and twin.info is None:
                twin.info = update.info  # the actions' S width and model (writes of S, §5.24)
            self._apply(update)

    # ------------------------------------------------------------------ the thread
    def _collect(self, update: Update) -> None:
        self._batch.append(update)

    def _hand_over(self) -> None:
        batch, self._batch = self._batch, []
        if batch and self._loop is not None:
            try:
                self._loop.call_soon_threadsafe(self._take, batch)
            except RuntimeError:  # the loop is closed: nobody to deliver to
                self._stop.set()

    def _link_changed(self, old: Any, new: Any) -> None:
        if threading.current_thread() is self.thread:
            self._collect(LinkChanged(str(new)))
            self._hand_over()
        # else: evaluated from the loop (session.refresh_link), which applies it itself

    def _open(self) -> None:
        """On the polling thread: make and open its client (OSError if the host does not resolve)."""
        client = PollClient(self.config, self._stop)
        self.client = client
        _drive(client.open(), self._stop)
        # The plain-function path (no coroutine per request, 3-13 % less CPU per round than the
        # burst mode's _Answer markers): the channel's wait calls this before each datagram.
        client._robot.interrupt = self._interrupt
        client.add_link_listener(self._link_changed)

    def _interrupt(self) -> None:
        """Before each datagram a request's wait reads: a stop ends the wait there (``stop()``
        sends one datagram to wake a blocked ``recvfrom``)."""
        if self._stop.is_set():
            raise _Stopped()

    def _one_round(self) -> bool:
        """On the polling thread: one round, its updates collected; False if stopped meanwhile."""
        self._wake.clear()
        started = self.clock.monotonic()
        try:
            _drive(self.round(), self._stop)
        except _Stopped:
            return False
        self.next_round_at = started + self.interval
        return True

    def _close(self) -> None:
        client = self.client
        if client is not None:
            try:
                _drive(client.close(), self._stop)
            except Exception:
                pass

    def _work(self, ended: asyncio.Future) -> None:
        stop, clock = self._stop, self.clock
        doing = "opening the poll thread's connection"
        try:
            self._open()
            doing = "the poll thread"
            while not stop.is_set():
                if not self._running.is_set():
                    self._wake.wait()
                    self._wake.clear()  # a wake-up while paused (a read registered) is no round
                    continue
                if not self._one_round():
                    return
                self._hand_over()
                self._wake.wait(max(0.0, self.next_round_at - clock.monotonic()))
        except _Stopped:
            pass
        except Exception as error:  # no socket (or a bug): say so; the data goes visibly stale
            self._collect(Problem(explain(error, doing)))
            self._hand_over()
        finally:
            self._close()
            _finished(self._loop, ended)


def _finished(loop: asyncio.AbstractEventLoop | None, ended: asyncio.Future) -> None:
    if loop is not None:
        try:
            loop.call_soon_threadsafe(_finish, ended)
        except RuntimeError:  # the loop is closed: nobody waits any more
            pass


def _finish(ended: asyncio.Future) -> None:
    if not ended.done():
        ended.set_result(None)


def _poke(port: Any) -> None:
    """One empty datagram to a port of the poll thread's client: its ``recvfrom`` returns (the
    datagram is counted foreign) and ``_wait`` sees the stop flag."""
    try:
        host, number = port.sockname[:2]
        family = port.sock.family
        if host in ("0.0.0.0", "::"):
            host = "::1" if family == socket.AF_INET6 else "127.0.0.1"
        with socket.socket(family, socket.SOCK_DGRAM) as sock:
            sock.sendto(b"", (host, number))
    except OSError:
        pass  # closed meanwhile: the thread is not waiting on it
