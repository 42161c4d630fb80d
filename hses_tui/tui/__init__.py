"""The pendant monitor (Textual). ``run_app(settings)`` is the only entry point the CLI needs.

Nothing here imports Textual at module import time: the scripting CLI must not pay for the UI.
"""

from __future__ import annotations

import os
from typing import Any

__all__ = ["run_app", "run_fleet"]


def run_app(settings: Any) -> int:
    """Open the monitor for ``settings`` (a ``hses_tui.config.Settings``); returns the exit code."""
    # SSH friendly defaults, before Textual reads its constants: no animations, a modest frame
    # rate, no smooth scrolling. The operator's own environment wins.
    os.environ.setdefault("TEXTUAL_ANIMATIONS", "none")
    os.environ.setdefault("TEXTUAL_FPS", "20")
    os.environ.setdefault("TEXTUAL_SMOOTH_SCROLL", "0")
    from .app import HsesApp

    app = HsesApp(settings, handle_signals=True)
    result = app.run(mouse=not settings.no_mouse)
    if app.return_code not in (None, 0):
        return int(app.return_code)
    return int(result or 0)


def run_fleet(settings: list[Any], demo: int = 0) -> int:
    """Open the fleet view of ``settings`` (one Settings per controller), or of ``demo``
    simulated controllers (``settings[0]`` gives the interval and folders); returns the exit code."""
    os.environ.setdefault("TEXTUAL_ANIMATIONS", "none")  # as run_app: SSH friendly
    os.environ.setdefault("TEXTUAL_FPS", "20")
    os.environ.setdefault("TEXTUAL_SMOOTH_SCROLL", "0")
    from .fleet import FleetApp

    app = FleetApp(settings, demo=demo, handle_signals=True)
    result = app.run(mouse=not settings[0].no_mouse)
    if app.return_code not in (None, 0):
        return int(app.return_code)
    return int(result or 0)
