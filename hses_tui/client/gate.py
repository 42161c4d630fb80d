"""Gate: at most ``limit`` requests in flight on one client, free to pass when a slot is open.

``asyncio.Semaphore`` costs a coroutine and a scan of its waiters on every acquire, even with
slots free: a tenth of a round trip's CPU (bench/RESULTS.md, benchmark 1). Here taking a free
slot is a plain call; only a request that must queue awaits.
"""

from __future__ import annotations

import collections

from ._aio import asyncio

__all__ = ["Gate"]


class Gate:
    """A counting gate. ``take_now()`` or ``await take()``, then exactly one ``give()``."""

    def __init__(self, limit: int) -> None:
        self._free = limit
        self._queue: collections.deque[asyncio.Future[None]] = collections.deque()

    def take_now(self) -> bool:
        """Take a slot if one is free and nobody queues before us; False otherwise."""
        if self._free > 0 and not self._queue:
            self._free -= 1
            return True
        return False

    async def take(self) -> None:
        """Wait for a slot (first come, first served)."""
        if self.take_now():
            return
        ticket = asyncio.get_running_loop().create_future()
        self._queue.append(ticket)
        try:
            await ticket
        except asyncio.CancelledError:
            if ticket.done() and not ticket.cancelled():
                self.give()  # handed a slot, then cancelled before using it: pass it on
            raise
        finally:
            if not ticket.done() or ticket.cancelled():
                try:
                    self._queue.remove(ticket)
                except ValueError:
                    pass

    def give(self) -> None:
        """Return a slot: straight to the first in the queue, or back to the free count."""
        while self._queue:
            ticket = self._queue.popleft()
            if not ticket.done():
                ticket.set_result(None)
                return
        self._free += 1
