"""Gate: at most ``limit`` requests in flight on one client; a stop (HOLD, servo off) goes first.

``asyncio.Semaphore`` costs a coroutine and a scan of its waiters on every acquire, even with
slots free: a tenth of a round trip's CPU (bench/RESULTS.md, benchmark 1). Here taking a free
slot is a plain call; only a request that must queue awaits.

Three queues, served in this order, first come first served in each: a stop (HOLD ON, servo
OFF), then a read's retry, then a new request. A read keeps its slot from one attempt to the
next unless a stop waits or is out (``stop_waits``): then it gives the slot back and queues as
a retry, before the requests that came after its first attempt. A stop may also be told how long to wait at most
(``wait``): after that it goes out beside the request in flight, one over the limit, never more
(PROTOCOL.md §10 "Concurrency": a controller answers each datagram; one busy with another
command may refuse it as busy, which the caller shows as a refusal and never resends).
docs/ARCHITECTURE.md, "A stop goes first", says why.
"""

from __future__ import annotations

import collections
import math

from ._aio import asyncio

__all__ = ["Gate", "STOP", "RETRY", "NEW"]

STOP, RETRY, NEW = 0, 1, 2  # the ranks of a taker that must queue


class Gate:
    """A counting gate. ``take_now()`` or ``await take(rank)``, then exactly one ``give()``."""

    def __init__(self, limit: int) -> None:
        self._free = limit  # below 0: a stop went out over the limit (at most one)
        self._queues: tuple[collections.deque[asyncio.Future[None]], ...] = (
            collections.deque(), collections.deque(), collections.deque())

    def take_now(self) -> bool:
        """Take a slot if one is free. A free slot means nobody waits in line: ``give`` hands a
        slot to the first live ticket before it counts one free (a cancelled ticket left in a
        queue for a moment is no one waiting)."""
        if self._free > 0:
            self._free -= 1
            return True
        return False

    async def take(self, rank: int = NEW, wait: float = math.inf) -> None:
        """Wait for a slot: stops first, then retries, then new requests, in order in each.

        ``wait`` (a stop only): after that many seconds without a slot, take one over the limit
        unless another stop already has."""
        if self.take_now():
            return
        loop = asyncio.get_running_loop()
        ticket = loop.create_future()
        queue = self._queues[rank]
        queue.append(ticket)
        timer = (loop.call_later(wait, self._overdraw, ticket)
                 if rank == STOP and wait < math.inf else None)
        try:
            await ticket
        except asyncio.CancelledError:
            if ticket.done() and not ticket.cancelled():
                self.give()  # handed a slot, then cancelled before using it: pass it on
            raise
        finally:
            if timer is not None:
                timer.cancel()
            if not ticket.done() or ticket.cancelled():
                try:
                    queue.remove(ticket)
                except ValueError:
                    pass

    def stop_waits(self) -> bool:
        """Whether a stop queues, or one is out over the limit: a read between two attempts
        then gives its slot back (to the stop, or paying the overdraft: never two in flight
        on a limit of one) and takes one again at the head of the retries (``take(RETRY)``)."""
        return self._free < 0 or any(not ticket.done() for ticket in self._queues[STOP])

    def _overdraw(self, ticket: asyncio.Future[None]) -> None:
        """A stop waited long enough: it goes out beside the request(s) in flight."""
        if ticket.done() or self._free < 0:
            return  # served meanwhile, or one is over the limit already: it keeps its place
        try:
            self._queues[STOP].remove(ticket)
        except ValueError:
            return
        self._free -= 1
        ticket.set_result(None)

    def give(self) -> None:
        """Return a slot: pay back an overdraft first, else hand it to the first in line (stops,
        retries, new requests), else count it free."""
        free = self._free
        if free >= 0:
            stops, retries, new = self._queues
            if stops or retries or new:
                for queue in self._queues:
                    while queue:
                        ticket = queue.popleft()
                        if not ticket.done():
                            ticket.set_result(None)
                            return
        self._free = free + 1
