"""One exported controller: a ControllerSession (hses_tui.session) polling it, the exporter's
reads registered on it, the controller's names (hses_tui.context: its name files, else the cache,
else the config's names_file), and an immutable snapshot refreshed after every update.

The session's poller reads the essentials each round (status; the model once; the active alarms
while the ALARM/ERROR bit is set); the exporter adds the executing job, each control group's
position and torque, and the watch list, in that order. Silence ends a round; a refusal marks
that one reading failed. Only reads are registered: the exporter never builds a write or
control operation, and its clients have writes and control off (exporter.py). The name files
are downloaded (a read on the file port) when the controller first answers, then every
NAMES_REFRESH seconds: a changed file is seen without a restart.
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from pathlib import Path
from typing import Any, Callable, Sequence

from hses_tui.session import Clock, ControllerSession, LinkChanged, PanelRead, StatusRead

from .snapshot import READINGS, AxisGroup, ControllerSnapshot
from .watch import WatchItem, read_watch

#: Axis names when model detection failed: one six-axis robot (PROTOCOL.md §5.5's default).
DEFAULT_GROUPS = {"R1": ("S", "L", "U", "R", "B", "T")}
NAMES_REFRESH = 600.0  # seconds; name files change when someone edits them on the pendant


class ExportedController:
    """``snapshot`` is always the latest complete picture of one controller."""

    def __init__(self, name: str, client: Any, interval: float,
                 watch: Sequence[WatchItem] = (), clock: Clock | None = None,
                 wall: Callable[[], float] = time.time, names: bool = True,
                 names_file: Path | None = None, cache_root: Path | None = None,
                 names_slots: asyncio.Semaphore | None = None) -> None:
        self.client = client
        self.wall = wall
        self.session = ControllerSession(name, client, clock, interval=interval)
        self._watch = tuple(watch)
        self.names: Any = None  # hses_tui.context.Names once known
        self._load_names = names
        self._names_file = names_file
        self._cache_root = cache_root
        self._answered = asyncio.Event()
        # Downloads shared with the other controllers: a few at a time, so that hundreds of them
        # starting together do not crowd out the polls (the names are labels, they can wait).
        self._names_slots = names_slots or asyncio.Semaphore(1)
        self._link_changes = 0
        self._cycle_started: float | None = None
        self._running: bool | None = None  # RUNNING as last read; None before the first status
        self._job_before: Any = None
        self.snapshot = ControllerSnapshot(name=name, address=self.session.address)
        self.session.register("job", lambda c: c.read_job())
        self.session.register("positions", lambda c: self._axes(c, torque=False))
        self.session.register("torque", lambda c: self._axes(c, torque=True))
        if self._watch:
            self.session.register("watch", lambda c: read_watch(c, self._watch, self.names))
        self.session.subscribe(self._took)

    async def run(self) -> None:
        """Poll until cancelled; never raises for a controller or network problem."""
        names = asyncio.create_task(self._keep_names()) if self._load_names else None
        try:
            await self.session.run()
        finally:
            if names is not None:
                names.cancel()
                with contextlib.suppress(asyncio.CancelledError):
                    await names

    async def _keep_names(self) -> None:
        from hses_tui.context import ControllerFiles, cached_names, load_names

        config = self.client.config
        cache = ControllerFiles.of(config.host, config.robot_port, self._cache_root)
        try:
            self._take_names(cached_names(cache, self._names_file, config.encoding).names)
        except Exception:  # names are labels: the numbers are exported without them
            pass
        while True:
            await self._answered.wait()  # no downloads towards a controller that is not there
            try:
                async with self._names_slots:
                    report = await load_names(self.client, cache, self._names_file)
                self._take_names(report.names)
            except asyncio.CancelledError:
                raise
            except Exception:
                pass  # load_names reports its problems; anything else: keep the names we have
            await asyncio.sleep(NAMES_REFRESH)  # pacing of the refresh, not synchronisation

    def _take_names(self, names: Any) -> None:
        self.names = names
        self._publish()

    # ------------------------------------------------------------------ reads
    def _groups(self, client: Any) -> dict[str, tuple[str, ...]]:
        info = getattr(client, "info", None)
        if info is None or not info.axes:
            return DEFAULT_GROUPS
        return {g: tuple(a for a in axes if a) for g, axes in info.axes.items() if any(axes)}

    async def _axes(self, client: Any, torque: bool) -> tuple[AxisGroup, ...]:
        out = []
        for group, axes in self._groups(client).items():
            if torque:
                values = (await client.read_torque(group)).values
            else:
                values = (await client.read_position(group)).axes
            out.append(AxisGroup(group, axes, tuple(float(v) for v in values[:len(axes)])))
        return tuple(out)

    # ------------------------------------------------------------------ the snapshot
    def _took(self, update: Any) -> None:
        if isinstance(update, LinkChanged):
            self._link_changes += 1
        elif isinstance(update, StatusRead):
            self._answered.set()
            if update.status.running and self._running is False:
                self._cycle_started = self.wall()  # RUNNING rose (not merely found on at start)
            self._running = update.status.running
        elif isinstance(update, PanelRead) and update.panel == "job":
            self._see_loop(update.data)
        self._publish()

    def _see_loop(self, job: Any) -> None:
        """A looping job (AUTO) keeps RUNNING on: a new cycle shows as the same job going back to
        an earlier line. Seen at the poll interval: a cycle shorter than one round is missed."""
        before = self._job_before
        if (self._running and before and before.name == job.name and job.line < before.line):
            self._cycle_started = self.wall()
        self._job_before = job

    def _publish(self) -> None:
        session = self.session
        polling = session.poll_client  # the counters of the client the rounds use (driver)
        stats = polling.stats.as_dict()
        stats["discarded"] = polling.stats.discarded
        stats["rtt_last_ms"] = session.rtt_ms
        info = session.info
        self.snapshot = ControllerSnapshot(
            name=session.name, address=session.address, link=session.link,
            link_changes=self._link_changes,
            rounds=session.poller.rounds if session.poller is not None else 0, stats=stats,
            model=getattr(info, "model", "") if info else "",
            software=getattr(info, "software_version", "") if info else "",
            readings={name: session.reading(name) for name in READINGS},
            cycle_started=self._cycle_started, stale_after=session.stale_after,
            names=len(self.names) if self.names is not None else 0,
            names_source=getattr(self.names, "source", "none") if self.names is not None else "none")
