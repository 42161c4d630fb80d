"""The pendant monitor (Textual). ``run_app(settings)`` is the only entry point the CLI needs.

Nothing here imports Textual at module import time: the scripting CLI must not pay for the UI.
"""

from __future__ import annotations

import os
from typing import Any

__all__ = ["run_app"]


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
