"""The one long-lived poll loop (run as a single exclusive worker by the app).

Each round reads the status essentials, the active alarms while the ALARM/ERROR bit is set, and
whatever the visible screen needs, strictly one after the other: a slow or silent controller makes
a round longer, it never piles up requests (no ``set_interval`` + exclusive worker, see
guides/textual.md §3.3). Results go out as coalescing messages. After silence the loop simply
keeps asking at its interval, so the app reconnects by itself when the controller answers again
(UDP has no connection to re-establish, PROTOCOL.md §10).
"""

from __future__ import annotations

import asyncio
from typing import Any, Awaitable, Callable

from textual.message import Message

from hses_tui.client import NoAnswer
from hses_tui.protocol import read_alarm_detail

from .clock import Clock
from .messages import AlarmsUpdated, ControllerDetected, LinkChanged, PollProblem, ScreenData, StatusUpdated
from .words import explain

#: Steps of the +/- keys, in seconds.
INTERVALS = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0)

ScreenRead = Callable[[Any], Awaitable[Any]]


class Poller:
    """Reads the controller in rounds and posts what it read; pause, interval and wake-up are live."""

    def __init__(
        self,
        client: Any,
        post: Callable[[Message], Any],
        clock: Clock,
        interval: float = 0.5,
        visible: Callable[[], tuple[str, ScreenRead | None]] = lambda: ("", None),
    ) -> None:
        self.client = client
        self.post = post
        self.clock = clock
        self.interval = interval
        self.visible = visible
        self.info: Any = None
        self.rounds = 0
        self.link = "OFFLINE"
        self.last_ok: float | None = None
        self._running = asyncio.Event()
        self._running.set()
        self._wake = asyncio.Event()
        self._had_alarms = False
        self._detect_failed = False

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
        self.interval = smaller[-1] if smaller else INTERVALS[0]
        self.wake()
        return self.interval

    def slower(self) -> float:
        larger = [i for i in INTERVALS if i > self.interval + 1e-9]
        self.interval = larger[0] if larger else INTERVALS[-1]
        self.wake()
        return self.interval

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
            await self.round()
            try:
                await asyncio.wait_for(self._wake.wait(), self.interval)
            except asyncio.TimeoutError:
                pass

    async def round(self) -> None:
        """One round: essentials, alarms when flagged, then the visible screen's data."""
        self.rounds += 1
        try:
            started = self.clock.monotonic()
            status = await self.client.read_status()
            rtt_ms = (self.clock.monotonic() - started) * 1000.0
            self.last_ok = self.clock.monotonic()
            self._set_link()
            self.post(StatusUpdated(status, rtt_ms))
            if self.info is None and not self._detect_failed:
                try:
                    self.info = await self.client.detect()
                except (asyncio.CancelledError, NoAnswer):
                    raise
                except Exception as error:  # the monitor works without it (default axis names, S16)
                    self._detect_failed = True
                    self.post(PollProblem(explain(error, "model detection")))
                else:
                    self.post(ControllerDetected(self.info))
            screen_id, read = self.visible()
            # Active alarms are essentials while a bit says there are some (and one round after,
            # to see them cleared), and always on the Alarms screen.
            if status.alarm or status.error or self._had_alarms or screen_id == "alarms":
                alarms = await self._active_alarms()
                self._had_alarms = bool(status.alarm or status.error or alarms)
                self.post(AlarmsUpdated(alarms))
            if read is not None:
                data = await read(self.client)
                self.post(ScreenData(screen_id, data))
        except asyncio.CancelledError:
            raise
        except NoAnswer:
            pass
        except Exception as error:  # a poll must never take the app down; say what happened
            self.post(PollProblem(explain(error, "reading the controller")))
        finally:
            self._set_link()

    async def _active_alarms(self) -> list[Any]:
        """Slots 1-4; with the sub-code strings of 0x30A (e.g. "[SV#1]") where the controller has it."""
        if self.info is None or not self.info.supports("alarm_detail"):
            return await self.client.read_active_alarms()
        alarms = []
        for slot in range(1, 5):
            alarm = await self.client.execute(read_alarm_detail(slot, encoding=self.client.config.encoding))
            if alarm.code == 0:
                break
            alarms.append(alarm)
        return alarms

    def _set_link(self) -> None:
        state = str(getattr(self.client, "link", "OFFLINE"))
        if state != self.link:
            self.link = state
            self.post(LinkChanged(state))
