"""Running the real app on the real simulator, and reading what the screen shows."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, AsyncIterator, Callable

from sim_helpers import running_sim, wait_until
from textual.notifications import Notify
from textual.pilot import Pilot

from hses_tui.config import Settings
from hses_tui.sim import Faults, RunningSimulator, SimConfig
from hses_tui.tui.app import HsesApp
from hses_tui.tui.clock import Clock
from hses_tui.tui.screen_text import screen_text  # noqa: F401 (re-exported for tests)


def settings_for(sim: RunningSimulator, tmp_path: Path, **overrides: Any) -> Settings:
    """Settings pointing at ``sim`` with short timeouts (silence is noticed fast)."""
    host, port = sim.robot_address
    _, file_port = sim.file_address
    (tmp_path / "downloads").mkdir(exist_ok=True)
    values: dict[str, Any] = dict(name="cell-test", host=host, robot_port=port, file_port=file_port,
                                  interval=0.25, timeout=0.2, retries=1, log_dir=tmp_path / "log",
                                  download_dir=tmp_path / "downloads")
    values.update(overrides)
    return Settings(**values)


@dataclass
class Monitor:
    """The app, its pilot, the simulator and every message the app handled."""

    app: HsesApp
    pilot: Pilot
    sim: RunningSimulator
    messages: list[Any] = field(default_factory=list)

    async def until(self, predicate: Callable[[], Any], timeout: float = 15.0, message: str = "") -> Any:
        """Wait (with a deadline) until ``predicate()`` holds, letting the app work meanwhile."""

        async def check() -> Any:
            await self.pilot.pause()
            return predicate()

        try:
            return await wait_until(check, timeout, message or "condition not met")
        except AssertionError as error:
            raise AssertionError(f"{error}; the screen shows:\n{self.text()}") from None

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
        """Go to a screen and wait until it has been filled by the poller at least once."""
        number = [p.SCREEN_ID for p in PANELS].index(screen_id) + 1
        await self.press(str(number))
        await self.until(lambda: self.app.active_id == screen_id)

    def notes(self) -> list[str]:
        """The text of every notification (toast) so far."""
        return [str(m.notification.message) for m in self.messages if isinstance(m, Notify)]

    def text(self) -> str:
        return screen_text(self.app)


from hses_tui.tui.app import PANELS  # noqa: E402  (after Monitor: used only at call time)


@contextlib.asynccontextmanager
async def monitor(tmp_path: Path, config: SimConfig | None = None, faults: Faults | None = None,
                  size: tuple[int, int] = (100, 30), clock: Clock | None = None,
                  prepare: Callable[[RunningSimulator], Any] | None = None,
                  **overrides: Any) -> AsyncIterator[Monitor]:
    """The monitor on a fresh simulator, after its first status read."""
    async with running_sim(config or SimConfig(motion=False), faults) as sim:
        if prepare is not None:
            prepare(sim)
        app = HsesApp(settings_for(sim, tmp_path, **overrides), clock=clock)
        messages: list[Any] = []
        async with app.run_test(size=size, message_hook=messages.append) as pilot:
            mon = Monitor(app, pilot, sim, messages)
            await mon.until(lambda: app.status is not None and app.info is not None,
                            message="the app never showed a status")
            yield mon


