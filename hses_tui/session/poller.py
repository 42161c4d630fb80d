"""The one long-lived poll loop of a session (no Textual: the TUI, an exporter or a fleet run it).

Each round reads the essentials (status; the model once; the active alarms while the ALARM/ERROR
bit is set, one round after, and always while "alarm history" is registered), then every read a
consumer registered (the visible screen's, a watch list...), strictly one after the other: a slow
or silent controller makes a round longer, it never piles up requests (guides/textual.md §3.3).
Every result goes to ``deliver`` as a plain frozen update (updates.py), each read's failure too,
so a panel knows its own age. After silence the loop keeps asking at its interval, so it
reconnects by itself when the controller answers again (UDP has no connection, PROTOCOL.md §10).
"""

from __future__ import annotations

import asyncio
from typing import Any, Awaitable, Callable

from hses_tui.client import NoAnswer
from hses_tui.protocol import HSESError, read_alarm_detail

from .clock import Clock
from .updates import AlarmsRead, Detected, PanelRead, Problem, ReadFailed, StatusRead, Update
from .words import explain, reason_of

__all__ = ["ALARM_HISTORY", "INTERVALS", "Poller", "Read"]

#: Steps of the +/- keys, in seconds.
INTERVALS = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0)

#: While a read is registered under this name, the active alarms are read every round.
ALARM_HISTORY = "alarm history"

#: A registered read: gets the client, returns the panel's data (raises for a failure).
Read = Callable[[Any], Awaitable[Any]]


class Poller:
    """Reads the controller in rounds and delivers what it read; pause, interval, wake-up and the
    registered reads are live."""

    def __init__(self, client: Any, deliver: Callable[[Update], Any], clock: Clock,
                 interval: float = 0.5) -> None:
        self.client = client
        self.deliver = deliver
        self.clock = clock
        self.interval = interval
        self.reads: dict[str, Read] = {}
        self.info: Any = None
        self.rounds = 0
        self.last_ok: float | None = None
        #: When the next round is due (the clock's monotonic time): the last round's start + interval.
        self.next_round_at: float | None = None
        self._running = asyncio.Event()
        self._running.set()
        self._wake = asyncio.Event()
        self._had_alarms = False
        self._detect_failed = False

    # ------------------------------------------------------------------ what is read
    def register(self, panel: str, read: Read) -> None:
        """Read ``read(client)`` every round for ``panel`` (replaces a previous read of that panel)."""
        self.reads[panel] = read
        self.wake()

    def unregister(self, panel: str) -> None:
        self.reads.pop(panel, None)

    # ------------------------------------------------------------------ control
    @property
    def paused(self) -> bool:
        return not self._running.is_set()

    def pause(self, paused: bool) -> None:
        if paused:
            self._running.clear()
        else:
            self._running.set()
            self.wake()

    def wake(self) -> None:
        """Start the next round now (screen changed, value written, interval changed)."""
        self._wake.set()

    def faster(self) -> float:
        smaller = [i for i in INTERVALS if i < self.interval - 1e-9]
        return self.set_interval(smaller[-1] if smaller else INTERVALS[0])

    def slower(self) -> float:
        larger = [i for i in INTERVALS if i > self.interval + 1e-9]
        return self.set_interval(larger[0] if larger else INTERVALS[-1])

    def set_interval(self, seconds: float) -> float:
        self.interval = min(max(float(seconds), INTERVALS[0]), INTERVALS[-1])
        self.wake()
        return self.interval

    # ------------------------------------------------------------------ loop
    async def run(self) -> None:
        """Poll until cancelled. Never raises for a controller or network problem."""
        while True:
            await self._running.wait()
            self._wake.clear()
            # The cadence counts from a round's start, so 1 Hz is 1 Hz however long the reads take;
            # a round longer than the interval is followed at once, never by a burst to catch up.
            started = self.clock.monotonic()
            await self.round()
            self.next_round_at = started + self.interval
            try:
                await asyncio.wait_for(self._wake.wait(), max(0.0, self.next_round_at - self.clock.monotonic()))
            except asyncio.TimeoutError:
                pass

    async def round(self) -> None:
        """One round: essentials, alarms when flagged, then the registered reads."""
        self.rounds += 1
        try:
            if not await self._essentials():
                return
            for panel, read in list(self.reads.items()):
                if not await self._read(panel, read) and str(getattr(self.client, "link", "")) == "OFFLINE":
                    return  # silence: the rest of the round would only wait out more timeouts
        except asyncio.CancelledError:
            raise
        except Exception as error:  # a poll must never take the consumer down; say what happened
            self.deliver(Problem(explain(error, "reading the controller")))

    async def _essentials(self) -> bool:
        client = self.client
        stats = getattr(client, "stats", None)
        retries = getattr(stats, "retries", 0)
        started = self.clock.monotonic()
        try:
            status = await client.read_status()
        except HSESError as error:
            self.deliver(ReadFailed("status", reason_of(error), self.clock.monotonic()))
            return False
        now = self.clock.monotonic()
        self.last_ok = now
        # The round trip of the last single attempt (issue 10 item 3): the read's own duration when
        # it took one attempt (the session's clock: fixed in tests), else the client's last figure.
        rtt_ms = (now - started) * 1000.0
        if getattr(stats, "retries", 0) != retries:
            rtt_ms = getattr(stats, "rtt_last_ms", None)
        self.deliver(StatusRead(status, rtt_ms, now))
        if self.info is None and not self._detect_failed:
            try:
                self.info = await client.detect()
            except (asyncio.CancelledError, NoAnswer):
                raise
            except Exception as error:  # the monitor works without it (default axis names, S16)
                self._detect_failed = True
                self.deliver(Problem(explain(error, "model detection")))
            else:
                self.deliver(Detected(self.info))
        # Active alarms are essentials while a bit says there are some (and one round after, to
        # see them cleared), and always while the alarms panel is read.
        if status.alarm or status.error or self._had_alarms or ALARM_HISTORY in self.reads:
            try:
                alarms = await self._active_alarms()
            except HSESError as error:
                self.deliver(ReadFailed("alarms", reason_of(error), self.clock.monotonic()))
                return not isinstance(error, NoAnswer)
            self._had_alarms = bool(status.alarm or status.error or alarms)
            self.deliver(AlarmsRead(tuple(alarms), self.clock.monotonic()))
        return True

    async def _read(self, panel: str, read: Read) -> bool:
        try:
            data = await read(self.client)
        except HSESError as error:
            # One read without an answer (the status did answer): the others still go on, each
            # panel keeps its own age (issue 10 item 2).
            self.deliver(ReadFailed(panel, reason_of(error), self.clock.monotonic()))
            return not isinstance(error, NoAnswer)
        self.deliver(PanelRead(panel, data, self.clock.monotonic()))
        return True

    async def _active_alarms(self) -> list[Any]:
        """Slots 1-4; with the sub-code strings of 0x30A (e.g. "[SV#1]") where the controller has it."""
        if self.info is None or not self.info.supports("alarm_detail"):
            return [a for a in await self.client.read_active_alarms() if not a.empty]
        alarms = []
        for slot in range(1, 5):
            alarm = await self.client.execute(read_alarm_detail(slot, encoding=self.client.config.encoding))
            if alarm.code == 0:
                break
            alarms.append(alarm)
        return alarms
