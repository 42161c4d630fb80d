"""Pilot tests of the monitor against the real simulator over loopback (127.0.0.1 only)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

# tests/sim_helpers.py is shared with the core's tests.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


@pytest.fixture(autouse=True)
def _steady_cursors(monkeypatch: pytest.MonkeyPatch) -> None:
    """Input cursors do not blink in tests (the app also keeps them steady; belt and braces)."""
    from textual.widgets import Input

    monkeypatch.setattr(Input, "_toggle_cursor", lambda self: None)


@pytest.fixture(autouse=True)
def _own_names_cache(monkeypatch: pytest.MonkeyPatch, tmp_path_factory: pytest.TempPathFactory) -> None:
    """The app caches the controller's name files and jobs in the user cache folder: each test
    gets its own, so no test sees another's (or the machine's) copies."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("cache")))
