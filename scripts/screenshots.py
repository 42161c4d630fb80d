#!/usr/bin/env python3
"""Write an SVG of each screen of the monitor into screenshots/, from the real app on the simulator.

    .venv/bin/python scripts/screenshots.py [--out screenshots] [--size 100x30]

The simulator runs in-process (the --demo cell, motion frozen so that the pictures do not change
from run to run) and the clock is fixed. A PNG next to each SVG is made with ``rsvg-convert`` (Debian: librsvg2-bin) or ImageMagick's
``convert`` when one works here; otherwise only SVGs are written.
"""

from __future__ import annotations

import argparse
import re
import asyncio
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hses_tui.config import Settings  # noqa: E402
from hses_tui.sim import SimConfig  # noqa: E402
from hses_tui.tui.app import HsesApp  # noqa: E402
from hses_tui.tui.clock import FixedClock  # noqa: E402
from hses_tui.tui.screens.editor import VariableEditor  # noqa: E402


async def until(pilot, predicate: Callable[[], bool], timeout: float = 15.0) -> None:
    """Wait for a condition (with a deadline), letting the app work meanwhile."""
    from textual.css.query import NoMatches

    def holds() -> bool:
        try:
            return bool(predicate())
        except NoMatches:  # the screen shown is still being built (hses_tui/tui/panes.py)
            return False

    deadline = time.monotonic() + timeout
    while not holds():
        if time.monotonic() > deadline:
            raise SystemExit("the app did not show its data in time")
        await pilot.pause(0.02)
    await pilot.pause()


async def settle(pilot, app: HsesApp) -> None:
    rounds = app.poller.rounds
    await until(pilot, lambda: app.poller.rounds >= rounds + 2)


async def shoot(out: Path, size: tuple[int, int]) -> list[Path]:
    settings = Settings(name="cell3", demo=True, interval=0.2, allow_writes=True,
                        log_dir=Path("/srv/hses-tui/log"), download_dir=Path("/srv/hses-tui/downloads"))
    app = HsesApp(settings, clock=FixedClock(), sim_config=SimConfig.demo_preset(motion=False))
    written: list[Path] = []
    async with app.run_test(size=size) as pilot:
        await until(pilot, lambda: app.status is not None and app.info is not None)
        # Motion is frozen so that pictures repeat; advance simulated time by hand instead, so the
        # job is a few lines in and the axes have moved (torque and following error non-zero).
        for _ in range(75):
            app.sim.tick(0.1)

        ready = {
            "dashboard": lambda: app.panel("dashboard").query_one("#axes").row_count >= 6,
            "alarms": lambda: app.panel("alarms").query_one("#history").row_count >= 5 and app.alarms,
            "io": lambda: app.panel("io").query_one("#io-table").row_count >= 8,
            "variables": lambda: app.panel("variables").query_one("#var-table").row_count >= 8,
            "files": lambda: len(app.panel("files").names) > 3,
            "system": lambda: app.panel("system").query_one("#meters").row_count >= 5,
            "log": lambda: len(app.events) >= 3,
        }
        for number, (screen_id, is_ready) in enumerate(ready.items(), 1):
            if screen_id == "alarms":
                # An active alarm (it stops the job), so that the alarm screen and the status bar show one.
                app.sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2, type=1,
                                          time="2024/05/14 09:12")
            app.action_show(screen_id)
            await until(pilot, lambda: app.active_id == screen_id and is_ready())
            await settle(pilot, app)
            name = f"{number}-{screen_id}.svg"
            written.append(Path(app.save_screenshot(filename=name, path=str(out))))

        # The variable editor and its old -> new confirmation.
        app.action_show("variables")
        await until(pilot, lambda: app.active_id == "variables")
        await pilot.press("e")
        await until(pilot, lambda: isinstance(app.screen, VariableEditor))
        await pilot.press("home", "ctrl+k", *"42")
        written.append(Path(app.save_screenshot(filename="8-edit-variable.svg", path=str(out))))
        await pilot.press("enter")
        await until(pilot, lambda: type(app.screen).__name__ == "Confirm")
        written.append(Path(app.save_screenshot(filename="9-confirm-write.svg", path=str(out))))
        await pilot.press("escape")
    return written


async def shoot_fleet(out: Path, size: tuple[int, int]) -> list[Path]:
    """The fleet view of ``--demo 6`` (cells frozen, clock fixed): one in alarm, one offline, one
    in TEACH, the others playing their jobs."""
    from hses_tui.tui.fleet import FleetApp

    settings = Settings(demo=True, interval=0.2, timeout=0.2, retries=1,
                        log_dir=Path("/srv/hses-tui/log"), download_dir=Path("/srv/hses-tui/downloads"))
    app = FleetApp([settings], demo=6, clock=FixedClock(), demo_motion=False)
    async with app.run_test(size=size) as pilot:
        await until(pilot, lambda: app.fleet is not None and all(m.client is not None for m in app.fleet.members))
        for member in app.fleet.members:  # a few lines into each job
            for _ in range(30 + 5 * app.fleet.members.index(member)):
                member.sim.tick(0.1)
        await until(pilot, lambda: "1 offline" in str(app.overview.query_one("#fleet-summary").render())
                    and all(m.session.info is not None for i, m in enumerate(app.fleet.members) if i != 2))
        rounds = [m.session.poller.rounds for m in app.fleet.members]
        await until(pilot, lambda: all(m.session.poller.rounds >= r + 2 for m, r in zip(app.fleet.members, rounds)))
        await pilot.pause(0.6)  # the overview repaints every 0.5 s at most
        return [Path(app.save_screenshot(filename="0-fleet.svg", path=str(out)))]


#: Textual's SVG: one <text> per styled run at its cell's x; a run's leading blanks are &#160;.
_RUN = re.compile(r'(<text [^>]*?x=")([0-9.]+)("[^>]*>)((?:&#160;)+)')
CELL = 12.2  # Textual's cell width in its SVG (0.61 em of 20 px)


def for_rasteriser(svg_text: str) -> str:
    """The SVG as librsvg draws it right: librsvg drops a run's leading &#160; and then draws the
    run where its first visible letter should not be ("PLAYREMOTE", "hHold"), so each run starts
    at its first visible cell instead; and a monospace font this machine has (Fira Code is a web
    font the converter cannot fetch) whose advance is Textual's 0.61 em cell."""
    def shift(match: re.Match) -> str:
        blanks = match.group(4).count("&#160;")
        return f"{match.group(1)}{float(match.group(2)) + blanks * CELL:g}{match.group(3)}"
    text = _RUN.sub(shift, svg_text)
    return text.replace('font-family: "Fira Code"', 'font-family: "DejaVu Sans Mono"').replace(
        "font-family: Fira Code, monospace", 'font-family: "DejaVu Sans Mono", monospace')


def to_png(svg: Path) -> Path | None:
    """PNG beside the SVG with rsvg-convert (Debian's librsvg2-bin) or ImageMagick, if one works here."""
    png = svg.with_suffix(".png")
    drawn = svg.with_name(svg.stem + ".raster.svg")
    drawn.write_text(for_rasteriser(svg.read_text(encoding="utf-8")), encoding="utf-8")
    try:
        return _convert(drawn, png)
    finally:
        drawn.unlink(missing_ok=True)


def _convert(svg: Path, png: Path) -> Path | None:
    commands = []
    if shutil.which("rsvg-convert"):
        commands.append(["rsvg-convert", "--background-color", "#000000", str(svg), "-o", str(png)])
    if shutil.which("convert"):
        commands.append(["convert", str(svg), str(png)])
    for command in commands:
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode == 0 and png.exists() and png.stat().st_size:
            return png
        png.unlink(missing_ok=True)
    return None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "screenshots")
    parser.add_argument("--size", default="100x30", help="terminal size, COLUMNSxROWS")
    parser.add_argument("--only", choices=["screens", "fleet"],
                        help="only the one-controller screens, or only the fleet view (0-fleet.svg, 120 columns)")
    args = parser.parse_args()
    columns, rows = (int(n) for n in args.size.lower().split("x"))
    args.out.mkdir(parents=True, exist_ok=True)
    written = [] if args.only == "fleet" else asyncio.run(shoot(args.out, (columns, rows)))
    if args.only != "screens":
        written += asyncio.run(shoot_fleet(args.out, (max(columns, 120), rows)))
    pngs = 0
    for svg in written:
        png = to_png(svg)
        pngs += png is not None
        print(f"wrote {svg.relative_to(ROOT) if svg.is_relative_to(ROOT) else svg}" + (f" and {png.name}" if png else ""))
    if not pngs:
        print("no PNGs: install rsvg-convert (apt-get install librsvg2-bin) to get them (SVGs only)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
