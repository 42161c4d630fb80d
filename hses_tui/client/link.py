"""Connection state and round-trip statistics of one controller link.

UDP has no connection, so "online" is an inference from recent exchanges: an answer proves the
controller is there; a timeout makes it doubtful; several in a row, or a long silence, make it
offline (PROTOCOL.md §10: no keep-alive exists, only request/answer).

The transitions, with hysteresis so that a lossy link does not flip the status bar:
- ONLINE -> TIMING OUT at the first unanswered request;
- TIMING OUT -> OFFLINE after ``offline_after`` unanswered requests in a row spanning at least
  ``offline_quiet`` seconds (a true outage is OFFLINE about a second after the first miss; a lossy
  link that still answers most reads stays TIMING OUT instead of flipping), or a silence of
  ``offline_silence`` seconds since the first of them;
- OFFLINE -> TIMING OUT at the first answer after a bad spell (heard, not yet steady);
- TIMING OUT -> ONLINE only after ``online_after`` answers in a row and ``settle`` seconds without
  a timeout: one answered request after a bad spell is not "online" again.
The very first answer of a link that never failed makes it ONLINE at once (nothing to doubt).
"""

from __future__ import annotations

import enum
import time
from typing import Callable

from hses_tui.protocol._plain import Plain

__all__ = ["LinkState", "LinkStats", "Link"]


class LinkState(enum.Enum):
    """What the operator sees in the status bar."""

    ONLINE = "ONLINE"
    TIMING_OUT = "TIMING OUT"
    OFFLINE = "OFFLINE"

    def __str__(self) -> str:
        return self.value


class LinkStats(Plain):
    """Counters of one client (both ports). Discarded answers never reach a caller.

    ``rtt_avg_ms`` is an exponentially weighted moving average (weight 1/8, as TCP's SRTT);
    ``last_ok`` is a ``time.monotonic()`` stamp of the latest answer, or None.
    A plain class (``==`` and ``repr`` over the fields, unhashable: protocol/_plain.py).
    """

    _FIELDS = ("sent", "answered", "timeouts", "retries", "discarded_late", "discarded_duplicate",
               "discarded_foreign", "discarded_malformed", "rtt_last_ms", "rtt_avg_ms", "last_ok")
    __slots__ = _FIELDS

    def __init__(self, sent: int = 0, answered: int = 0, timeouts: int = 0, retries: int = 0,
                 discarded_late: int = 0, discarded_duplicate: int = 0, discarded_foreign: int = 0,
                 discarded_malformed: int = 0, rtt_last_ms: float | None = None,
                 rtt_avg_ms: float | None = None, last_ok: float | None = None) -> None:
        self.sent = sent
        self.answered = answered
        self.timeouts = timeouts
        self.retries = retries
        self.discarded_late = discarded_late
        self.discarded_duplicate = discarded_duplicate
        self.discarded_foreign = discarded_foreign
        self.discarded_malformed = discarded_malformed
        self.rtt_last_ms = rtt_last_ms
        self.rtt_avg_ms = rtt_avg_ms
        self.last_ok = last_ok

    @property
    def discarded(self) -> int:
        """All datagrams thrown away, whatever the reason."""
        return (self.discarded_late + self.discarded_duplicate + self.discarded_foreign
                + self.discarded_malformed)

    def as_dict(self) -> dict[str, float | int | None]:
        """Plain values, for --json output and logs."""
        return {name: getattr(self, name) for name in self._FIELDS}


Listener = Callable[[LinkState, LinkState], None]
_ONLINE = LinkState.ONLINE
_monotonic = time.monotonic


class Link:
    """Derives LinkState from answers and timeouts; notifies listeners on every change."""

    RTT_WEIGHT = 0.125

    def __init__(self, stats: LinkStats, *, offline_after: int = 3, offline_silence: float = 5.0,
                 offline_quiet: float = 1.0, online_after: int = 3, settle: float = 1.0) -> None:
        self.stats = stats
        self.offline_after = offline_after
        self.offline_silence = offline_silence
        self.offline_quiet = offline_quiet
        self.online_after = online_after
        self.settle = settle
        self.consecutive_failures = 0
        self.consecutive_answers = 0
        self._state = LinkState.OFFLINE
        self._first_failure: float | None = None
        self._last_failure: float | None = None  # None: this link never failed
        self._listeners: list[Listener] = []

    @property
    def state(self) -> LinkState:
        # A single timeout after a long silence is already "offline": nothing has been heard for
        # offline_silence seconds although we asked.
        if self._state is LinkState.TIMING_OUT and self._first_failure is not None:
            quiet = time.monotonic() - self._first_failure
            if quiet >= self.offline_silence or (
                    self.consecutive_failures >= self.offline_after and quiet >= self.offline_quiet):
                self._set(LinkState.OFFLINE)
        return self._state

    def add_listener(self, listener: Listener) -> None:
        """Call ``listener(old, new)`` whenever the state changes."""
        self._listeners.append(listener)

    def remove_listener(self, listener: Listener) -> None:
        if listener in self._listeners:
            self._listeners.remove(listener)

    def answered(self, rtt_s: float, now: float = 0.0) -> None:
        """An answer came ``rtt_s`` after its request; ``now``: the caller's monotonic reading
        of when (the blocking driver's one reading per answer: bench 1), else read here."""
        stats = self.stats
        stats.answered += 1
        rtt_ms = stats.rtt_last_ms = rtt_s * 1000.0
        average = stats.rtt_avg_ms
        stats.rtt_avg_ms = rtt_ms if average is None else average + self.RTT_WEIGHT * (rtt_ms - average)
        now = stats.last_ok = now or _monotonic()
        if self._state is _ONLINE:
            # Every answer of a healthy link ends here, with no more writes: a link is ONLINE
            # only with no failure since (timed_out leaves ONLINE at once), and the answers in a
            # row count only on the way back to it.
            return
        self.consecutive_failures = 0
        self.consecutive_answers += 1
        self._first_failure = None
        steady = (self._last_failure is None
                  or (self.consecutive_answers >= self.online_after and now - self._last_failure >= self.settle))
        self._set(LinkState.ONLINE if steady else LinkState.TIMING_OUT)

    def timed_out(self) -> None:
        self.stats.timeouts += 1
        self.consecutive_failures += 1
        self.consecutive_answers = 0
        now = self._last_failure = time.monotonic()
        if self._first_failure is None:
            self._first_failure = now
        if self._state is LinkState.ONLINE:
            self._set(LinkState.TIMING_OUT)
        self.state  # noqa: B018 - re-evaluates the misses-in-a-row and silence rules

    def _set(self, new: LinkState) -> None:
        old, self._state = self._state, new
        if old is not new:
            for listener in list(self._listeners):
                listener(old, new)
