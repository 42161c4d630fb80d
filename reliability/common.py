"""Shared pieces of the fault matrix: result rows, condition waits, simulator / client / app set-up.

Waits are conditions with a deadline (never a sleep used as synchronisation); every loop is bounded.
"""

from __future__ import annotations

import asyncio
import contextlib
import inspect
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, AsyncIterator, Callable

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.sim import Faults, RunningSimulator, SimConfig, Simulator, serve
from hses_tui.tui.screen_text import screen_text  # noqa: F401 (re-exported for tests)

LOOPBACK = "127.0.0.1"


@dataclass
class Row:
    """One line of the fault matrix: what was injected, what was done, what happened.

    ``ok`` is the verdict against the safety rules (wrong values 0, writes applied at most once,
    nothing partial, no crash); ``figures`` are the raw numbers behind ``result``.
    """

    fault: str
    done: str
    result: str = ""
    ok: "bool | str" = False  # True = PASS, False = FAIL, or a word such as "LIMIT"
    figures: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Scale:
    """How much work each scenario does: ``quick`` for CI, ``full`` for scripts/fault_matrix.py."""

    reads: int = 60
    writes: int = 20
    app_seconds: float = 1.5
    slow_app_checks: bool = True  # app checks that wait out the 2 s file timeout several times
    late_reads: int = 3_000  # reads (robot port) / transfers (file port) under late duplicates

    @classmethod
    def quick(cls) -> "Scale":
        return cls(reads=30, writes=10, app_seconds=1.0, slow_app_checks=False, late_reads=1_000)

    @classmethod
    def full(cls) -> "Scale":
        return cls(reads=600, writes=150, app_seconds=5.0, late_reads=100_000)


class Deadline(AssertionError):
    """A condition was not met in time."""


async def wait_until(predicate: Callable[[], Any], timeout: float = 5.0, message: str = "") -> Any:
    """Poll ``predicate`` (sync or async) until truthy; ``Deadline`` after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    delay = 0.005
    while True:
        value = predicate()
        if inspect.isawaitable(value):
            value = await value
        if value:
            return value
        if time.monotonic() >= deadline:
            raise Deadline(message or f"condition not met within {timeout} s")
        await asyncio.sleep(delay)
        delay = min(delay * 2, 0.02)


@contextlib.asynccontextmanager
async def simulator(config: SimConfig | None = None, faults: Faults | None = None) -> AsyncIterator[RunningSimulator]:
    """The simulator on two free loopback ports (motion frozen unless the config says otherwise)."""
    sim = Simulator(config or SimConfig(motion=False))
    running = await serve(sim, host=LOOPBACK, robot_port=0, file_port=0, faults=faults)
    try:
        yield running
    finally:
        await running.close()


def client_for(sim: RunningSimulator, *, writes: bool = False, **overrides: Any) -> HSESClient:
    """A real client aimed at ``sim`` with short timeouts (so faults show quickly)."""
    host, port = sim.robot_address
    _, file_port = sim.file_address
    values: dict[str, Any] = dict(host=host, robot_port=port, file_port=file_port, timeout=0.1,
                                  file_timeout=0.25, retries=2, retry_delay=0.0)
    values.update(overrides)
    return HSESClient(ClientConfig(**values), permissions=Permissions(writes=writes, control=False))


def settings_for(sim: RunningSimulator, folder: Path, **overrides: Any) -> Any:
    """App settings pointing at ``sim``: 10 Hz polling, 0.2 s timeout, one retry."""
    from hses_tui.config import Settings

    host, port = sim.robot_address
    _, file_port = sim.file_address
    (folder / "downloads").mkdir(parents=True, exist_ok=True)
    values: dict[str, Any] = dict(name="cell-fault", host=host, robot_port=port, file_port=file_port,
                                  interval=0.1, timeout=0.2, retries=1, log_dir=folder / "log",
                                  download_dir=folder / "downloads")
    values.update(overrides)
    return Settings(**values)


@dataclass
class AppRun:
    """The real app under pilot on a running simulator, and every message it handled.

    The fault matrix drives the app with it, and so do the app's tests (tests/tui/tui_helpers.py).
    ``patience``: how long ``until`` waits unless told otherwise."""

    app: Any
    pilot: Any
    sim: RunningSimulator
    messages: list[Any] = field(default_factory=list)
    patience: float = 5.0

    async def until(self, predicate: Callable[[], Any], timeout: float | None = None, message: str = "") -> Any:
        """Wait (with a deadline) until ``predicate()`` holds, letting the app work meanwhile.

        It holds once it holds after a ``pilot.pause()`` (the app has handled every message queued
        and is idle). While it does not hold, it is polled without the pause: the app runs meanwhile
        anyway, and a pause at every poll cost 3-17 ms of CPU (Textual posts a message to each
        widget of the screen) and more time than the app's work (issue 14: the suite's CPU)."""
        async def check() -> Any:
            if not predicate():
                return False
            await self.pilot.pause()
            return predicate()

        try:
            return await wait_until(check, self.patience if timeout is None else timeout, message)
        except Deadline as exc:
            raise Deadline(f"{exc}; the screen shows:\n{self.text()}") from None

    def text(self) -> str:
        return screen_text(self.app)

    def bar(self) -> str:
        """The two status-bar lines as shown."""
        return "\n".join(self.text().splitlines()[:2])

    def notes(self) -> list[str]:
        """The text of every notification (toast) so far."""
        from textual.notifications import Notify

        return [str(m.notification.message) for m in self.messages if isinstance(m, Notify)]

    async def press(self, *keys: str) -> None:
        await self.pilot.press(*keys)
        await self.pilot.pause()

    async def type(self, text: str) -> None:
        await self.pilot.press(*text)

    async def click(self, selector: str) -> None:
        """Click a widget of the current screen once it is laid out; fail if the click did not land
        (a click before layout can hit the modal's backdrop instead, which cancels the dialog)."""
        def placed() -> bool:
            try:
                return self.app.screen.query_one(selector).region.area > 0
            except Exception:
                return False

        await self.until(placed, message=f"{selector} never laid out")
        assert await self.pilot.click(selector), f"the click on {selector} did not land"
        await self.pilot.pause()

    async def show(self, screen_id: str) -> None:
        """Go to a screen and wait until it is the active one."""
        from hses_tui.tui.app import PANELS

        number = [p.SCREEN_ID for p in PANELS].index(screen_id) + 1
        await self.press(str(number))
        # Shown, and built (a screen is built the first time it is shown: hses_tui/tui/panes.py).
        await self.until(lambda: self.app.active_id == screen_id and self.app.built(screen_id) is not None,
                         message=f"screen {screen_id} not shown")

    async def jump(self, screen_id: str, address: str) -> None:
        """Go to ``address`` on a paged screen (Variables, I/O) as an operator does: g, type, enter."""
        await self.show(screen_id)
        await self.press("g")
        await self.type(address)
        await self.press("enter")


@contextlib.asynccontextmanager
async def app_on(sim: RunningSimulator, folder: Path, size: tuple[int, int] = (100, 30),
                 wait_status: bool = True, record: bool = True, **overrides: Any) -> AsyncIterator[AppRun]:
    """The monitor on ``sim``, by default after its first status read (ONLINE).
    ``record``: keep every message the app handles (tests; not for a soak)."""
    from hses_tui.tui.app import HsesApp

    app = HsesApp(settings_for(sim, folder, **overrides))
    messages: list[Any] = []
    async with app.run_test(size=size, message_hook=messages.append if record else None) as pilot:
        run = AppRun(app, pilot, sim, messages)
        if wait_status:
            await run.until(lambda: app.status is not None and app.info is not None, 10.0,
                        "the app never showed a status")
        yield run


def verdict_word(row: Row) -> str:
    if row.ok is True:
        return "PASS"
    if row.ok is False:
        return "FAIL"
    return str(row.ok)


def format_table(rows: list[Row], width: int = 200) -> str:
    """A plain-text table: fault | what was done | result | verdict."""
    headers = ("fault", "what was done", "result", "ok")
    cells = [(r.fault, r.done, r.result, verdict_word(r)) for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h) for i, h in enumerate(headers)]
    widths[2] = min(widths[2], max(40, width - widths[0] - widths[1] - 12))

    def fmt(values: tuple[str, ...]) -> str:
        return " | ".join(v.ljust(w) if i < 3 else v for i, (v, w) in enumerate(zip(values, widths)))

    out = [fmt(headers), "-+-".join("-" * w for w in widths)]
    out += [fmt(c) for c in cells]
    return "\n".join(out)


def markdown_table(rows: list[Row]) -> str:
    """The same table in Markdown (docs/RELIABILITY.md)."""
    out = ["| fault | what was done | result | verdict |", "|---|---|---|---|"]
    for r in rows:
        word = verdict_word(r)
        cells = [r.fault, r.done, r.result, f"**{word}**" if word == "FAIL" else word]
        out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(out)


async def run_scenarios(scenarios: list[Callable], scale: "Scale", folder: Path) -> list["Row"]:
    """Run each scenario in a folder of its own; a scenario that breaks becomes a failed row."""
    from hses_tui.protocol import HSESError

    rows = []
    for scenario in scenarios:
        sub = folder / scenario.__name__
        sub.mkdir(parents=True, exist_ok=True)
        try:
            rows.append(await scenario(sub, scale))
        except (AssertionError, HSESError, OSError) as exc:
            rows.append(Row(scenario.__name__.replace("_", " "), "", f"scenario failed: {exc}", False))
    return rows
