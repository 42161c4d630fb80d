"""Several controllers polled by one process: one ControllerSession each (its own client, poller
and link state), all in one event loop. No Textual, no Rich.

Each session polls on its own task, so a silent controller's timeouts lengthen only its own
rounds (session/poller.py); the others never wait for it. While the overview is shown every
session reads what the overview shows and no more: the essentials (status, the model once, the
active alarms while flagged) and the executing job (``FLEET_JOB``). The controller the operator
opens reads its screen's data besides (the app registers those reads on that session only).
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from hses_tui.session import Clock, ControllerSession, StatusRead

from .overview import FLEET_JOB, OverviewRow, row_of

__all__ = ["Member", "Fleet", "RTT_ROUNDS"]

#: Status reads whose median round trip a line of the overview shows.
RTT_ROUNDS = 8


@dataclass
class Member:
    """One controller of the fleet. ``problem``: why its client could not be opened, or ""."""

    name: str
    settings: Any
    session: ControllerSession
    problem: str = ""
    server: Any = None  # a demo's in-process simulator server (closed with the fleet)
    sim: Any = None

    @property
    def client(self) -> Any:
        return self.session.client

    def __post_init__(self) -> None:
        self._rtts: collections.deque[float] = collections.deque(maxlen=RTT_ROUNDS)
        self.session.subscribe(self._took)

    def _took(self, update: Any) -> None:
        if isinstance(update, StatusRead) and update.rtt_ms is not None:
            self._rtts.append(update.rtt_ms)

    @property
    def rtt_ms(self) -> float | None:
        """The median round trip of the last RTT_ROUNDS status reads: a line of the overview
        says how the link is, without repainting on every millisecond of jitter."""
        return statistics.median(self._rtts) if self._rtts else None

    def row(self) -> OverviewRow:
        return row_of(self.name, self.session, self.problem, self.rtt_ms)


async def _read_job(client: Any) -> Any:
    return await client.read_job()


class Fleet:
    """``members`` in the order given; ``open()`` makes and opens their clients, ``run()`` polls
    them all until cancelled, ``close()`` closes every client (and a demo's simulators)."""

    def __init__(self, members: Sequence[Member]) -> None:
        self.members = list(members)
        names = [m.name for m in self.members]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"{', '.join(twice)} is given twice; each controller once")

    @classmethod
    def of(cls, settings: Sequence[Any], clock: Clock | None = None) -> "Fleet":
        """One member per Settings (hses_tui.config), named after its profile or host."""
        clock = clock or Clock()
        members = []
        for s in settings:
            name = s.name or s.host
            members.append(Member(name, s, ControllerSession(
                name, clock=clock, interval=float(s.interval), log_dir=Path(s.log_dir),
                address=f"{s.host}:{s.robot_port}")))
        return cls(members)

    def member(self, name: str) -> Member:
        for m in self.members:
            if m.name == name:
                return m
        raise KeyError(name)

    def __len__(self) -> int:
        return len(self.members)

    # ------------------------------------------------------------------ the clients
    async def open(self, make_client: Callable[[Member], Any] | None = None) -> None:
        """Open every member's client at once; one that cannot be opened (a host name that does
        not resolve) is marked with its problem and the others go on."""
        await asyncio.gather(*(self._open(m, make_client) for m in self.members))

    async def _open(self, member: Member, make_client: Callable[[Member], Any] | None) -> None:
        from hses_tui.client import HSESClient

        s = member.settings
        try:
            client = make_client(member) if make_client else HSESClient(s.client_config(), s.permissions())
            await client.open()
        except OSError as error:
            member.problem = (f"cannot open the connection to {s.host}: {error.strerror or error}; "
                              "check the address in the config file")
            member.session.log("link", member.problem)
            return
        member.session.connect(client)
        self.overview(member, True)

    def overview(self, member: Member, shown: bool) -> None:
        """Read (or stop reading) what the overview shows beyond the essentials: the job."""
        if shown:
            member.session.register(FLEET_JOB, _read_job)
            member.session.poll_now()
        else:
            member.session.unregister(FLEET_JOB)

    async def run(self) -> None:
        """Poll every opened member, each on its own task, until cancelled."""
        tasks = [asyncio.create_task(m.session.run(), name=f"poll {m.name}")
                 for m in self.members if m.client is not None]
        try:
            await asyncio.gather(*tasks)
        finally:
            for task in tasks:
                task.cancel()
            for task in tasks:
                with contextlib.suppress(asyncio.CancelledError, Exception):
                    await task

    async def close(self) -> None:
        for member in self.members:
            client = member.client
            if client is not None:
                with contextlib.suppress(Exception):
                    await client.close()
            if member.server is not None:
                with contextlib.suppress(Exception):
                    await member.server.close()

    # ------------------------------------------------------------------ what the overview shows
    def rows(self) -> list[OverviewRow]:
        return [m.row() for m in self.members]

    def armed(self) -> list[tuple[Member, str]]:
        """The members with writes or control armed, and what ("WRITES", "WRITES+CONTROL"...)."""
        out = []
        for m in self.members:
            row_armed = [k.upper() for k in ("writes", "control") if m.session.actions.armed(k)]
            if row_armed:
                out.append((m, "+".join(row_armed)))
        return out
