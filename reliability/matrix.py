"""The whole fault matrix: network, controller, local, concurrency, terminal and screen rows, and
what the app says about its own data (app: each panel's freshness, the link word)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from .common import Row, Scale
from .controller import controller_rows
from .freshness import freshness_rows
from .local import local_rows
from .network import NETWORK_FAULTS, network_rows
from .screen import screen_rows
from .terminal import terminal_rows

GROUPS = ("network", "controller", "local", "terminal", "screen", "app")


async def run_matrix(scale: Scale, groups: tuple[str, ...] = GROUPS, app_timing: bool = True,
                     progress=None) -> list[Row]:
    """Every row, in order. ``app_timing``: also time OFFLINE / STALE / recovery in the app for
    every network fault (slower)."""
    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="hses-faults-") as tmp:
        folder = Path(tmp)
        if "network" in groups:
            for name in NETWORK_FAULTS:
                rows += await network_rows(scale, folder / "net" if app_timing else None, [name])
                if progress:
                    progress(rows[-1])
        for group, runner in (("controller", controller_rows), ("local", local_rows), ("terminal", terminal_rows),
                              ("screen", screen_rows), ("app", freshness_rows)):
            if group in groups:
                sub = folder / group
                sub.mkdir()
                for row in await runner(scale, sub):
                    rows.append(row)
                    if progress:
                        progress(row)
    return rows
