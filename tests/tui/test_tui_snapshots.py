"""Snapshots of every screen (pytest-textual-snapshot; sync tests, as the plugin requires).

Deterministic: the demo cell with motion off, a fixed clock (data age 0, fixed log times), fixed
folder names; each run waits (with a deadline) until the screen shows its data.
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path
from typing import Callable

import pytest
from textual.css.query import NoMatches

from hses_tui.config import Settings
from hses_tui.sim import SimConfig
from hses_tui.tui.app import HsesApp
from hses_tui.tui.clock import FixedClock

FOLDER = Path("/srv/hses-tui")  # shown on screen only; nothing is written in these tests
#: The Dashboard's watch list: a variable, a named byte and a signal (80x24 shows it under the axes).
WATCH = ("D010", "B000", "#20010")


def demo_app() -> HsesApp:
    # A long timeout: on a loaded machine a 0.5 s one retried, and the bar's "1 retry in the
    # last minute" took the room of the address and model at 80 columns (test_help failed so).
    settings = Settings(name="cell3", demo=True, interval=0.2, timeout=5.0, log_dir=FOLDER / "log",
                        download_dir=FOLDER / "downloads", watch=WATCH)
    return HsesApp(settings, clock=FixedClock(), sim_config=SimConfig.demo_preset(motion=False))


async def until(pilot, predicate: Callable[[HsesApp], bool], timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not holds(predicate, pilot.app):
        if time.monotonic() > deadline:
            raise AssertionError("the screen never showed its data")
        await asyncio.sleep(0.02)
    await pilot.pause()


def holds(predicate: Callable[[HsesApp], bool], app: HsesApp) -> bool:
    try:
        return predicate(app)
    except NoMatches:  # the screen shown is still being built (hses_tui/tui/panes.py)
        return False


def shown(screen_id: str, ready: Callable[[HsesApp], bool]):
    async def run_before(pilot) -> None:
        await until(pilot, lambda app: app.status is not None and app.info is not None)
        app = pilot.app
        # The controller's names and the executing job's listing come over the file port after
        # the first status (tui/context.py): every screen is taken with both in.
        await until(pilot, lambda app: app.context.report is not None and app.context.report.fresh
                    and app.context.job is not None)
        app.action_show(screen_id)
        await until(pilot, lambda app: app.active_id == screen_id and ready(app))
        # One more full round so every table has the same (motionless) values.
        rounds = app.poller.rounds
        await until(pilot, lambda app: app.poller.rounds >= rounds + 2)

    return run_before


def table_rows(screen_id: str, table: str, rows: int = 1) -> Callable[[HsesApp], bool]:
    return lambda app: app.panel(screen_id).query_one(f"#{table}").row_count >= rows


def whole_page(screen_id: str, table: str) -> Callable[[HsesApp], bool]:
    """A paged screen's page fitted to its table (named_pages.py) and all read."""
    def ready(app: HsesApp) -> bool:
        panel = app.panel(screen_id)
        rows = panel.query_one(f"#{table}").row_count
        fitted = panel.query_one(f"#{table}").scrollable_content_region.height - panel.page <= 1
        return rows == panel.page and fitted and panel._cursor_at is None
    return ready


SCREENS = {
    "dashboard": lambda app: table_rows("dashboard", "axes", 6)(app) and set(WATCH) <= set(
        app.panel("dashboard").query_one("WatchList").read_at),
    "alarms": table_rows("alarms", "history", 5),
    "io": whole_page("io", "io-table"),
    "variables": whole_page("variables", "var-table"),
    "files": lambda app: len(app.panel("files").names) > 3 and "bytes" in str(
        app.panel("files").query_one("#preview-info").content),  # the selected job's preview in
    "system": table_rows("system", "meters", 5),
    "log": lambda app: len(app.events) >= 2,
}


@pytest.mark.parametrize("screen_id", list(SCREENS))
def test_screen_80x24(snap_compare, screen_id):
    assert snap_compare(demo_app(), terminal_size=(80, 24), run_before=shown(screen_id, SCREENS[screen_id]))


def test_dashboard_120x40(snap_compare):
    assert snap_compare(demo_app(), terminal_size=(120, 40), run_before=shown("dashboard", SCREENS["dashboard"]))


def test_dashboard_200x50(snap_compare):
    assert snap_compare(demo_app(), terminal_size=(200, 50), run_before=shown("dashboard", SCREENS["dashboard"]))


def test_help(snap_compare):
    async def run_before(pilot) -> None:
        await shown("dashboard", SCREENS["dashboard"])(pilot)
        await pilot.press("question_mark")
        await pilot.pause()

    assert snap_compare(demo_app(), terminal_size=(80, 24), run_before=run_before)
