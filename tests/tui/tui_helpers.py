"""Running the real app on the real simulator, and reading what the screen shows."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, AsyncIterator, Callable

from sim_helpers import running_sim

from reliability.common import AppRun
from reliability.common import settings_for as _settings_for
from hses_tui.config import Settings
from hses_tui.sim import Faults, RunningSimulator, SimConfig
from hses_tui.tui.app import HsesApp
from hses_tui.tui.clock import Clock
from hses_tui.tui.screen_text import screen_text  # noqa: F401 (re-exported for tests)


def settings_for(sim: RunningSimulator, tmp_path: Path, **overrides: Any) -> Settings:
    """Settings pointing at ``sim`` with short timeouts (silence is noticed fast)."""
    return _settings_for(sim, tmp_path, **{"name": "cell-test", "interval": 0.25, **overrides})


@dataclass
class Monitor(AppRun):
    """The app under pilot: the fault matrix's driver (reliability/common.py), more patient."""

    patience: float = 15.0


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


