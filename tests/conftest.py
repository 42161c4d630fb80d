"""Fixtures for every test: how long Textual's pilot waits for the app to settle.

The pilot tests (tests/tui/, the fault matrix's app checks) drive the real app with Textual's
``Pilot``: after each key and each ``pilot.pause()`` it waits until the process is idle, by
sleeping 20 ms at a time until one sleep passes with under 1 ms of CPU (textual/_wait.py; up to
1 s while the app is busy, as in a transfer). That is up to 40 ms a key even when the app handled
it in 2: typing a file name cost half a second, and most of a pilot test's time was these sleeps.
Here the same rule is applied at 5 ms steps (idle = under 0.25 ms of CPU in one step, the same 5 %
share), so the pilot still waits for the app to settle, in finer steps (issue 14: the suite in
3 minutes). The snapshot tests keep Textual's own steps: their pictures are compared pixel for
pixel and were made with them.
"""

from __future__ import annotations

import pytest

#: Textual's idle test in steps of this many seconds (its own: 1/50 s), same CPU share.
IDLE_STEP = 0.005


@pytest.fixture(autouse=True)
def _pilot_waits_in_short_steps(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    if "snap_compare" in request.fixturenames:
        return
    from textual import _wait

    share = _wait.SLEEP_IDLE / _wait.SLEEP_GRANULARITY
    monkeypatch.setattr(_wait, "SLEEP_GRANULARITY", IDLE_STEP)
    monkeypatch.setattr(_wait, "SLEEP_IDLE", IDLE_STEP * share)
