"""Request ids of one local UDP port, handed out so that a late answer can never fit a newer request.

An answer carries one byte of identity, the request id (PROTOCOL.md §10). A network that
duplicates an answer and delivers the copy seconds late hands it to whichever request holds that
id on that port when it arrives. So an id is given out again only after it has been unused for
``hold`` seconds (answered, timed out or abandoned alike), least recently used first: a copy that
arrives within ``hold`` of the first finds the id closed and is counted, never delivered.

Pure bookkeeping, the clock is passed in: any driver (asyncio here, a blocking one later) can use
it. A port serves at most 255 ids per ``hold``; ``transport.Channel`` opens more ports (a second
key the network cannot confuse: the controller answers the source port that asked) when one runs
short.
"""

from __future__ import annotations

import collections
import math

__all__ = ["FIRST_ID", "LAST_ID", "IdBook", "LATE", "DUPLICATE", "FOREIGN"]

FIRST_ID = 1
LAST_ID = 255
# What an answer to an id that is not in flight is (LinkStats counts each).
LATE = "late"            # its request timed out: the answer came after we gave up
DUPLICATE = "duplicate"  # its request was answered: this is a second copy
FOREIGN = "foreign"      # never ours on this port


class IdBook:
    """The 255 ids of one port: ``take(now)`` one, ``give_back(id, now)`` it when done."""

    __slots__ = ("hold", "_free", "_released", "_timed_out")

    def __init__(self, hold: float) -> None:
        self.hold = hold
        # Released longest ago first. Every id is held equally long, so the first is also the
        # first to be ready: taking and checking cost O(1), whatever the traffic.
        self._free: collections.deque[int] = collections.deque(range(FIRST_ID, LAST_ID + 1))
        self._released = [-math.inf] * (LAST_ID + 1)
        self._timed_out = bytearray(LAST_ID + 1)

    def take(self, now: float) -> int | None:
        """The least recently used id, if it has been unused for ``hold``; None otherwise."""
        free = self._free
        if free and now - self._released[free[0]] >= self.hold:
            return free.popleft()
        return None

    def give_back(self, request_id: int, now: float, timed_out: bool = False) -> None:
        """The exchange on ``request_id`` is over: from now on, answers to it are discarded."""
        self._released[request_id] = now
        self._timed_out[request_id] = timed_out
        self._free.append(request_id)

    @property
    def in_use(self) -> int:
        """Ids taken and not given back (counted from the free ones: no count kept per request)."""
        return LAST_ID - FIRST_ID + 1 - len(self._free)

    def ready_at(self) -> float:
        """When ``take`` will next succeed (inf while every id is in flight)."""
        return self._released[self._free[0]] + self.hold if self._free else math.inf

    def last_used(self) -> float:
        """When the port was last given an id back (-inf if never)."""
        return self._released[self._free[-1]] if self._free else -math.inf

    def idle_since(self, now: float) -> float:
        """Seconds since the last exchange on this port ended; 0 while one is in flight."""
        return 0.0 if self.in_use else now - self.last_used()

    def upcoming(self, n: int) -> list[int]:
        """The next ``n`` ids ``take`` would give (for tests and the fault matrix)."""
        return list(self._free)[:n]

    def classify(self, request_id: int) -> str:
        """What an answer to ``request_id``, not in flight, is: LATE, DUPLICATE or FOREIGN."""
        if not FIRST_ID <= request_id <= LAST_ID or self._released[request_id] == -math.inf:
            return FOREIGN
        return LATE if self._timed_out[request_id] else DUPLICATE

    def timed_out_ids(self) -> list[int]:
        """Free ids whose last exchange timed out (held like the others; for the soak's log)."""
        return [i for i in self._free if self._timed_out[i]]
