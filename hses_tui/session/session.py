"""One controller's session: the client, its poller, the latest data with its ages, the link, the
controller info, the audit trail and the operator's actions, without any UI.

A TUI shows one session; a fleet is several; a replay is a session with no client fed by
``apply(update)`` from a recording; an exporter is sessions without an app. Consumers subscribe
to the plain updates of updates.py (after the session has taken them in) and read the state.
"""

from __future__ import annotations

import collections
import os
from pathlib import Path
from typing import Any, Callable

from .actions import OperatorActions, Slots
from .audit import AuditTrail
from .clock import Clock
from .poller import Poller, Read
from .reading import Reading, stale_after
from .updates import (AlarmsRead, Detected, Event, LinkChanged, PanelRead, Problem, ReadFailed, StatusRead,
                      Update)

__all__ = ["PANELS", "ControllerSession"]

#: The panels whose age a session keeps (plus any panel a consumer registers a read for).
PANELS = ("status", "job", "positions", "torque", "alarms", "io", "variables", "watch")

#: What can drive a session's poll rounds (``driver=``).
DRIVERS = ("asyncio", "thread")

#: Lines of the session's log kept in memory (the audit file keeps the writes for good).
MAX_EVENTS = 2000

Listener = Callable[[Update], Any]


def _alarm_key(alarm: Any) -> tuple:
    return (alarm.code, alarm.data, str(alarm.time))


class ControllerSession:
    """``name``: the controller's name for the log and the audit; ``client``: an ``HSESClient``
    (or None: fed by ``apply`` only, or connected later with ``connect``); ``log_dir``: where the
    audit trail goes (None: not written)."""

    def __init__(self, name: str, client: Any = None, clock: Clock | None = None, *,
                 interval: float = 0.5, log_dir: Path | str | None = None, address: str = "",
                 driver: str | None = None) -> None:
        self.name = name
        #: What drives the poll rounds: "asyncio" (the session's client, on the loop) or "thread"
        #: (poll_thread.py: a worker thread with its own blocking client; the actions stay on
        #: the session's client). None: $HSES_TUI_POLL_DRIVER, else "asyncio".
        self.driver = driver or os.environ.get("HSES_TUI_POLL_DRIVER", "") or "asyncio"
        if self.driver not in DRIVERS:
            raise ValueError(f"poll driver {self.driver!r}: one of {', '.join(DRIVERS)}")
        self.clock = clock or Clock()
        self.client: Any = None
        self.poller: Poller | None = None
        self.address = address
        self.readings: dict[str, Reading] = {panel: Reading() for panel in PANELS}
        self.alarms: list[Any] = []
        self.new_alarms: list[Any] = []  # raised by the last AlarmsRead
        self._cleared: list[Any] = []  # cleared by the last AlarmsRead
        self.info: Any = None
        self.link = "OFFLINE"
        self.rtt_ms: float | None = None
        self.problem = ""
        self.events: list[Event] = []
        self.audit = AuditTrail(Path(log_dir), name, self.clock) if log_dir is not None else None
        self.slots = Slots()
        self.actions = OperatorActions(self)
        self._interval = float(interval)
        self._paused = False
        self._listeners: list[Listener] = []
        self._retries: collections.deque[tuple[float, int]] = collections.deque()
        #: The parts read less often than every round (``register(every=)``) -> their cadence, s.
        self._every: dict[str, float] = {}
        if client is not None:
            self.connect(client)

    # ------------------------------------------------------------------ wiring
    def connect(self, client: Any) -> None:
        """Use ``client`` (opened by the caller) and build the poller around it."""
        self.client = client
        self.address = self.address or getattr(client, "address", "")
        if self.driver == "thread":
            from .poll_thread import ThreadPoller  # the link comes from the thread's own client

            self.poller = ThreadPoller(client.config, self.apply, self.clock, self._interval, twin=client)
            self.poller.pause(self._paused)
            return
        self.poller = Poller(client, self.apply, self.clock, self._interval)
        self.poller.pause(self._paused)
        add = getattr(client, "add_link_listener", None)
        if add is not None:
            # Every change as it happens, not sampled once a round (issue 10 item 3).
            add(lambda old, new: self.apply(LinkChanged(str(new))))

    @property
    def poll_client(self) -> Any:
        """The client the poll rounds use (its link and counters): the thread's own with the
        "thread" driver once it runs, else the session's client."""
        polling = getattr(self.poller, "client", None)
        return polling if polling is not None else self.client

    def subscribe(self, listener: Listener) -> None:
        """``listener(update)`` after every update the session took in."""
        self._listeners.append(listener)

    def unsubscribe(self, listener: Listener) -> None:
        if listener in self._listeners:
            self._listeners.remove(listener)

    async def run(self) -> None:
        """Poll until cancelled (needs a client)."""
        if self.poller is None:
            raise RuntimeError("this session has no client to poll")
        await self.poller.run()

    def register(self, panel: str, read: Read, every: float | None = None) -> None:
        """Read ``read(client)`` every round for ``panel``; its results and age are kept under that name.
        ``every``: the read brings data only every so many seconds (None, "nothing new", between):
        the part's age is still its last good read's, and it is stale only that much later."""
        self.readings.setdefault(panel, Reading())
        if every is None:
            self._every.pop(panel, None)
        else:
            self._every[panel] = float(every)
        if self.poller is not None:
            self.poller.register(panel, read)

    def unregister(self, panel: str) -> None:
        if self.poller is not None:
            self.poller.unregister(panel)

    def poll_now(self) -> None:
        """Read again now (a page changed, a value was written)."""
        if self.poller is not None:
            self.poller.wake()

    # ------------------------------------------------------------------ pace
    @property
    def interval(self) -> float:
        return self.poller.interval if self.poller is not None else self._interval

    def set_interval(self, seconds: float) -> float:
        if self.poller is not None:
            self._interval = self.poller.set_interval(seconds)
        else:
            self._interval = float(seconds)
        return self._interval

    @property
    def paused(self) -> bool:
        return self._paused

    def pause(self, paused: bool) -> None:
        self._paused = paused
        if self.poller is not None:
            self.poller.pause(paused)
        self.log("app", "polling paused" if paused else "polling resumed")

    @property
    def stale_after(self) -> float:
        return stale_after(self.interval)

    # ------------------------------------------------------------------ what is known
    @property
    def status(self) -> Any:
        return self.readings["status"].value

    def reading(self, panel: str) -> Reading:
        return self.readings.get(panel) or Reading()

    def age(self, panel: str) -> float | None:
        return self.reading(panel).age(self.clock.monotonic())

    def stale_after_for(self, panel: str) -> float:
        """When ``panel``'s data is stale: a part read every 5 s (the System screen) is allowed its
        cadence on top of the rounds any part may miss, so it does not go STALE between its reads."""
        return self.stale_after + self._every.get(panel, 0.0)

    def too_old(self, panel: str) -> bool:
        """Never read, or older than its own threshold (a failed read alone is not "too old")."""
        age = self.age(panel)
        return age is None or age > self.stale_after_for(panel)

    def stale(self, panel: str) -> bool:
        return self.reading(panel).stale(self.clock.monotonic(), self.stale_after_for(panel))

    def freshness(self, panel: str) -> str:
        """"" when ``panel`` is fresh; else its header's words ("STALE 12 s: no answer to ...")."""
        return self.reading(panel).describe(self.clock.monotonic(), self.stale_after_for(panel))

    def oldest_age(self, panels: tuple[str, ...] | list[str]) -> float | None:
        """The age of the oldest of ``panels`` (None if one was never read)."""
        ages = [self.age(p) for p in panels]
        if not ages or any(a is None for a in ages):
            return None
        return max(a for a in ages if a is not None)

    def retries_last_minute(self) -> int:
        """Read attempts that had to be repeated in the last 60 s (counted apart from the round trip)."""
        # Counted at each status read: paused (or no read for a minute), none were in the last minute.
        if not self._retries or self._retries[-1][0] < self.clock.monotonic() - 60.0:
            return 0
        return self._retries[-1][1] - self._retries[0][1]

    def refresh_link(self) -> None:
        """Re-evaluate the link's silence rule (client/link.py) without a request."""
        if self.client is not None:
            state = str(getattr(self.poll_client, "link", self.link))
            if state != self.link:
                self.apply(LinkChanged(state))

    # ------------------------------------------------------------------ the log
    def log(self, kind: str, text: str) -> Event:
        """A line of the session's log, time from the session's clock."""
        event = Event(self.clock.now().strftime("%H:%M:%S"), kind, text)
        self.apply(event)
        return event

    # ------------------------------------------------------------------ taking updates in
    def apply(self, update: Update) -> None:
        """Take in one update (from the poller, a recording, a test) and tell the listeners."""
        if isinstance(update, StatusRead):
            self.readings["status"] = self.readings["status"].good(update.status, update.at)
            self.rtt_ms = update.rtt_ms
            self.problem = ""
            self._count_retries(update.at)
        elif isinstance(update, AlarmsRead):
            self._alarms_read(update)
        elif isinstance(update, PanelRead):
            reading = self.reading(update.panel)
            # None is "nothing new this round": no read, so it does not clear a failure (the part
            # stays STALE with its reason until a real one). A part with a cadence (the System
            # screen between its 5-s reads) keeps its last good read's value and age: the data on
            # screen is that old. Without one (the alarm history, read again at each new alarm the
            # round's active-alarm read finds), the round confirmed what is shown.
            if update.data is not None:
                self.readings[update.panel] = reading.good(update.data, update.at)
            elif not reading.problem and update.panel not in self._every:
                self.readings[update.panel] = reading.good(reading.value, update.at)
        elif isinstance(update, ReadFailed):
            self.readings[update.panel] = self.reading(update.panel).failed(update.reason, update.at)
            self._count_retries(update.at)
        elif isinstance(update, LinkChanged):
            if update.state == self.link:
                return
            self.link = update.state
        elif isinstance(update, Detected):
            self.info = update.info
        elif isinstance(update, Problem):
            self.problem = update.text
        elif isinstance(update, Event):
            self.events.append(update)
            del self.events[:-MAX_EVENTS]
        for listener in list(self._listeners):
            listener(update)
        # Log lines that follow from an update go out after it (listeners see cause, then effect).
        if isinstance(update, LinkChanged):
            what = {"ONLINE": "controller answers", "TIMING OUT": "answers are late or missing",
                    "OFFLINE": "no answer"}.get(update.state, "")
            self.log("link", f"{update.state}: {what} ({self.address})")
        elif isinstance(update, Detected):
            info = update.info
            self.log("link", f"controller: {getattr(info, 'model', '?')} {getattr(info, 'software_version', '')}"
                             f", S variables {getattr(info, 's_width', 16)} bytes")
        elif isinstance(update, AlarmsRead):
            for alarm in self.new_alarms:
                self.log("alarm", f"raised {alarm.code:04d} {alarm.name} (sub {alarm.data}, {alarm.time})")
            for alarm in self._cleared:
                self.log("alarm", f"cleared {alarm.code:04d} {alarm.name}")

    def _alarms_read(self, update: AlarmsRead) -> None:
        old = {_alarm_key(a): a for a in self.alarms}
        new = {_alarm_key(a): a for a in update.alarms if not getattr(a, "empty", False)}
        self.new_alarms = [a for k, a in new.items() if k not in old]
        self._cleared = [a for k, a in old.items() if k not in new]
        self.alarms = list(new.values())
        self.readings["alarms"] = self.readings["alarms"].good(tuple(self.alarms), update.at)

    def _count_retries(self, at: float) -> None:
        stats = getattr(self.poll_client, "stats", None)
        if stats is None:
            return
        self._retries.append((at, int(stats.retries)))
        while self._retries and self._retries[0][0] < at - 60.0:
            self._retries.popleft()
