"""The exporter: one poller per controller on the asyncio loop, one HTTP server (prometheus_client,
its own thread) that serves ``/metrics`` from the pollers' latest snapshots.

    exporter = Exporter([Target("cell3", ClientConfig("192.168.10.31"))], interval=1.0)
    await exporter.start()          # binds 127.0.0.1:9108 unless told otherwise
    exporter.url                    # http://127.0.0.1:9108/metrics
    await exporter.close()

Read-only by construction: every client is built here with ``Permissions()`` (writes and control
off), so even a bug that built a write would be refused before anything was sent
(client.execute's permission check), and the pollers only ever call read methods.
"""

from __future__ import annotations

import asyncio
import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from hses_tui.client import ClientConfig, HSESClient, Permissions, Unreachable
from hses_tui.session import Clock

from .collector import HsesCollector
from .poll import ExportedController
from .snapshot import ControllerSnapshot
from .watch import WatchItem

DEFAULT_LISTEN = ("127.0.0.1", 9108)  # 9108: free in the Prometheus default port allocations
NAME_DOWNLOADS = 4  # controllers whose name files are downloaded at the same time


@dataclass(frozen=True)
class Target:
    """One controller to export: its ``controller`` label, how to reach it, what to watch."""

    name: str
    config: ClientConfig
    watch: tuple[WatchItem, ...] = ()
    interval: float | None = None  # seconds between poll rounds; None: the exporter's
    names_file: Path | None = None  # names where the controller has no name files


class Exporter:
    """Polls every target and serves their metrics; ``start()`` then ``close()``."""

    def __init__(self, targets: Sequence[Target], interval: float = 1.0,
                 listen: tuple[str, int] = DEFAULT_LISTEN,
                 clock: Clock | None = None, names: bool = True,
                 cache_root: Path | None = None) -> None:
        names = [t.name for t in targets]
        if not targets:
            raise ValueError("nothing to export: give at least one controller")
        if len(set(names)) != len(names):
            raise ValueError("two controllers have the same name: " + ", ".join(
                sorted({n for n in names if names.count(n) > 1})))
        self.targets = list(targets)
        self.interval = interval
        self.listen = listen
        self.clock = clock or Clock()
        self.names = names  # False: no name files are downloaded (labels without names)
        self.cache_root = cache_root  # the name files' cache (None: the user cache folder)
        self.polls: list[ExportedController] = []
        self.collector = HsesCollector(self.snapshots, self.clock.monotonic)
        self._tasks: list[asyncio.Task] = []
        self._server = None
        self._thread = None

    def snapshots(self) -> list[ControllerSnapshot]:
        return [p.snapshot for p in self.polls]

    @property
    def address(self) -> tuple[str, int]:
        """Where /metrics is served (the real port when 0 was asked for)."""
        if self._server is None:
            return self.listen
        host, port = self._server.server_address[:2]
        return host, port

    @property
    def url(self) -> str:
        host, port = self.address
        return f"http://{'[' + host + ']' if ':' in host else host}:{port}/metrics"

    async def start(self) -> None:
        """Open every client (sockets only: nothing is sent yet), bind the HTTP port (OSError if
        it is taken), then start polling."""
        from prometheus_client import CollectorRegistry, ProcessCollector, start_http_server

        names_slots = asyncio.Semaphore(NAME_DOWNLOADS)
        try:
            for target in self.targets:
                client = HSESClient(target.config, Permissions(writes=False, control=False))
                try:
                    await client.open()
                except OSError as exc:
                    raise Unreachable(f"cannot reach {target.name} ({target.config.host}): "
                                      f"{exc.strerror or exc}") from None
                self.polls.append(ExportedController(
                    target.name, client, target.interval or self.interval, target.watch,
                    self.clock, names=self.names, names_file=target.names_file,
                    cache_root=self.cache_root, names_slots=names_slots))
            registry = CollectorRegistry(auto_describe=False)
            registry.register(self.collector)
            ProcessCollector(registry=registry)  # the exporter's own CPU and memory
            host, port = self.listen
            self._server, self._thread = start_http_server(port, host, registry)
        except BaseException:
            await self.close()
            raise
        # Spread the first rounds over one interval: N controllers polled in phase would send
        # N requests at the same instant every round (bursts that a busy loop answers late).
        n = len(self.polls)
        self._tasks = [asyncio.create_task(self._poll(p, p.session.interval * i / n),
                                           name=f"poll {p.snapshot.name}")
                       for i, p in enumerate(self.polls)]

    @staticmethod
    async def _poll(poll: ExportedController, delay: float) -> None:
        if delay:
            await asyncio.sleep(delay)  # pacing of the first round, not synchronisation
        await poll.run()

    async def close(self) -> None:
        for task in self._tasks:
            task.cancel()
        for task in self._tasks:
            with contextlib.suppress(asyncio.CancelledError):
                await task
        self._tasks = []
        if self._server is not None:
            server, self._server = self._server, None
            await asyncio.to_thread(server.shutdown)
            server.server_close()
        for poll in self.polls:
            await poll.client.close()
        self.polls = []

    async def __aenter__(self) -> "Exporter":
        await self.start()
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()
