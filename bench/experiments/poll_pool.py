"""Experiment (issue 14, not part of the product): many sessions' poll rounds on a few threads,
for the fleet and the exporter, where a thread per session is too many at 256.

Measured and dropped (bench/RESULTS.md, "Issue 14: the poll thread"): the rounds of one worker
run one after another, so a worker's throughput is one request per round trip. Against the
simulator at full speed it matched the asyncio poller's CPU per round (284 against 303 µs at
N = 64, 0.94x, loaded machine), but at a real controller's pace (15 ms service) 4 workers polled
64 controllers at 0.6 rounds/s instead of 10 (16 sessions x 6 requests x 15 ms per pass), with
panels stale: a fleet needs its waits to overlap, which the asyncio client does.

    python -m bench.experiments.poll_pool [--seconds 4]

``PooledPoller`` is a ThreadPoller (poll_thread.py: its own blocking client, reads only, one
hand-over per round, prompt stop) whose rounds run on a worker of a ``PollPool``: up to
``threads`` workers, each serving several sessions' rounds one after another as they fall due,
and handing every round of one pass to the asyncio side in one ``call_soon_threadsafe``. A
session stays on its worker (its client is used by that thread only), except:

- **A silent controller gets a thread of its own.** After a round in which its link was not
  ONLINE (a timeout), the session moves to a solo worker until it answers steadily again, so
  its timeouts do not hold up the others' rounds. The round in which it fell silent is the one
  that delays its worker's other sessions (by that round's timeouts: ``timeout`` x attempts).
"""

from __future__ import annotations

import asyncio
import math
import threading
from typing import Any, Callable

from hses_tui.session.clock import Clock
from hses_tui.session.poll_thread import ThreadPoller, _finished, _Stopped
from hses_tui.session.updates import Problem, Update
from hses_tui.session.words import explain

__all__ = ["PollPool", "PooledPoller", "default_pool", "THREADS"]

#: Workers of the default pool: a round of a healthy controller costs a few hundred µs of CPU,
#: so a few threads serve hundreds of controllers at 1-10 Hz (bench 12).
THREADS = 4


class _Wake:
    """A pooled poller's wake-up: its own flag and its worker's Event (the threading.Event
    calls the Poller makes: set, clear, is_set)."""

    def __init__(self) -> None:
        self.flag = False
        self.event: threading.Event | None = None

    def set(self) -> None:
        self.flag = True
        event = self.event
        if event is not None:
            event.set()

    def clear(self) -> None:
        self.flag = False

    def is_set(self) -> bool:
        return self.flag


class PooledPoller(ThreadPoller):
    """A ThreadPoller whose rounds run on ``pool`` (the default pool when None)."""

    def __init__(self, config: Any, deliver: Callable[[Update], Any], clock: Clock,
                 interval: float = 0.5, twin: Any = None, pool: "PollPool | None" = None) -> None:
        super().__init__(config, deliver, clock, interval, twin)
        self.pool = pool
        self._wake = _Wake()  # type: ignore[assignment]
        self._ended: asyncio.Future | None = None

    async def run(self) -> None:
        """Poll on the pool until cancelled; returns once no worker uses this session any more."""
        if self._ended is not None:
            raise RuntimeError("this poller already runs")
        loop = self._loop = asyncio.get_running_loop()
        ended = self._ended = loop.create_future()
        (self.pool or default_pool()).add(self)
        try:
            await asyncio.shield(ended)
            await loop.create_future()  # ended by itself (no socket): a Problem says so
        finally:
            self.stop()
            if not ended.done():
                await asyncio.shield(ended)  # the rest of one datagram's wait at most


def _take_all(done: list[tuple[PooledPoller, list[Update]]]) -> None:
    """On the loop: every round of one pass of a worker, each session's in order."""
    for poller, batch in done:
        poller._take(batch)


class _Worker:
    def __init__(self, pool: "PollPool", name: str, solo: bool = False) -> None:
        self.pool = pool
        self.solo = solo
        self.pollers: list[PooledPoller] = []
        self.event = threading.Event()
        self.thread = threading.Thread(target=self._work, daemon=True, name=name)

    def take(self, poller: PooledPoller) -> None:
        """(Under the pool's lock.) Serve ``poller`` from now on."""
        self.pollers.append(poller)
        poller.thread = self.thread
        poller._wake.event = self.event
        self.event.set()

    def _work(self) -> None:
        pool = self.pool
        while True:
            with pool.lock:
                pollers = list(self.pollers)
                if not pollers:
                    pool._gone(self)
                    return
            self.event.clear()
            done: list[tuple[PooledPoller, list[Update]]] = []
            wait = math.inf
            for poller in pollers:
                if poller._stop.is_set():
                    self._retire(poller)
                    continue
                if poller.client is None:
                    try:
                        poller._open()
                    except _Stopped:
                        self._retire(poller)
                        continue
                    except Exception as error:  # the socket could not be made: say so
                        poller._collect(Problem(explain(error, "opening the poll connection")))
                        poller._hand_over()
                        self._retire(poller)
                        continue
                if not poller._running.is_set():
                    continue  # paused: pause(False) wakes this worker
                clock = poller.clock
                due = poller.next_round_at
                if poller._wake.flag or due is None or due <= clock.monotonic():
                    if not poller._one_round():
                        self._retire(poller)
                        continue
                    batch, poller._batch = poller._batch, []
                    if batch:
                        done.append((poller, batch))
                    if self._leaves(poller):
                        self._hand_over(done)  # its rounds so far go before the new worker's
                        done = []
                        pool.move(poller, self)
                        continue
                wait = min(wait, poller.next_round_at - clock.monotonic())
            self._hand_over(done)
            if wait > 0 and self.pollers:  # none left: the top of the loop ends the thread
                self.event.wait(None if wait == math.inf else wait)

    def _leaves(self, poller: PooledPoller) -> bool:
        """A silent controller goes to a worker of its own; back to the pool once ONLINE."""
        online = str(getattr(poller.client, "link", "")) == "ONLINE"
        return online == self.solo

    def _hand_over(self, done: list[tuple[PooledPoller, list[Update]]]) -> None:
        by_loop: dict[int, tuple[asyncio.AbstractEventLoop, list]] = {}
        for poller, batch in done:
            if poller._loop is not None:
                by_loop.setdefault(id(poller._loop), (poller._loop, []))[1].append((poller, batch))
        for loop, rounds in by_loop.values():
            try:
                loop.call_soon_threadsafe(_take_all, rounds)
            except RuntimeError:  # that loop is closed: nobody to deliver to
                for poller, _ in rounds:
                    poller._stop.set()

    def _retire(self, poller: PooledPoller) -> None:
        with self.pool.lock:
            if poller in self.pollers:
                self.pollers.remove(poller)
        poller._close()
        if poller._ended is not None:
            _finished(poller._loop, poller._ended)


class PollPool:
    """Up to ``threads`` workers shared by the sessions added to it, plus a worker of its own
    for each silent controller. Workers start with their first session and end with their last
    (nothing is left running once every session has stopped)."""

    def __init__(self, threads: int = THREADS) -> None:
        if threads < 1:
            raise ValueError("a poll pool needs at least one thread")
        self.threads = threads
        self.lock = threading.Lock()
        self.workers: list[_Worker] = []
        self._solo: list[_Worker] = []
        self._made = 0

    def add(self, poller: PooledPoller) -> None:
        with self.lock:
            self._shared().take(poller)

    def _shared(self) -> _Worker:
        if len(self.workers) < self.threads:
            return self._start(solo=False)
        return min(self.workers, key=lambda w: len(w.pollers))

    def _start(self, solo: bool) -> _Worker:
        self._made += 1
        worker = _Worker(self, f"poll {'solo' if solo else 'pool'} {self._made}", solo)
        (self._solo if solo else self.workers).append(worker)
        worker.thread.start()
        return worker

    def move(self, poller: PooledPoller, worker: _Worker) -> None:
        """(On ``worker``'s thread, between two rounds.) To a solo worker, or back to the pool."""
        with self.lock:
            if poller not in worker.pollers:
                return
            worker.pollers.remove(poller)
            (self._shared() if worker.solo else self._start(solo=True)).take(poller)

    def _gone(self, worker: _Worker) -> None:
        """(Under the lock.) A worker with nothing to serve ends."""
        for group in (self.workers, self._solo):
            if worker in group:
                group.remove(worker)


_default: PollPool | None = None
_default_lock = threading.Lock()


def default_pool() -> PollPool:
    """The process's pool (made at its first use)."""
    global _default
    with _default_lock:
        if _default is None:
            _default = PollPool()
        return _default


def _pooled(pool: PollPool):
    def make(session: Any) -> None:
        client, before = session.client, session.poller
        session.poller = PooledPoller(client.config, session.apply, session.clock, session.interval,
                                      twin=client, pool=pool)
        session.poller.reads = dict(before.reads)  # the reads registered so far
    return make


def main() -> None:
    import argparse
    import sys

    from bench.b12_poll_thread import window
    from bench.common import SimProcess

    parser = argparse.ArgumentParser(prog="python -m bench.experiments.poll_pool")
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--count", type=int, default=64)
    args = parser.parse_args()
    for service in (0, 15):
        with SimProcess(count=args.count, demo=True, config={"motion": True},
                        faults={"service_ms": service}) as sim:
            for turn in range(2):
                for driver in ("asyncio", "thread", "pool")[::1 if turn % 2 == 0 else -1]:
                    extra = {"make_session": _pooled(PollPool())} if driver == "pool" else {}
                    result = asyncio.run(window(sim.addresses, "thread" if driver == "pool" else driver,
                                                args.seconds, **extra))
                    print(f"service {service} ms, N = {args.count}, {driver}: "
                          + ", ".join(f"{k}={v:.2f}" for k, v in result.items()), flush=True)
    sys.exit(0)


if __name__ == "__main__":
    main()
