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

The pilot's other wait, ``Pilot._wait_for_screen`` (after each ``press`` and in each ``pause``),
posts a callback to the app and to every widget of the screen (60-130) and waits until each has
run it: 3-10 ms of CPU a call, nearly all for widgets with nothing queued. Here only the ones with work
waiting get one (a message queued or being handled, idle callbacks, or a widget not started yet):
the same condition, "everything queued so far has been handled".

The garbage collector: a third of a pilot test's CPU was full collections (gen 2), each walking
every object of the worker: the ~80,000 of the imports, and up to 1,024 dead widgets' style caches
that Textual 8.2.8 keeps alive (``StylesCache.get_inner_outer`` is an ``lru_cache`` on a method, so
its key holds the instance and every strip it cached: Textualize/textual#6665), growing by ~10,000
objects a test. The imports are frozen once collected (``gc.freeze``: never garbage, never walked
again) and that cache is emptied after each test (it maps two colours to two styles: emptied, it is
refilled with the same values). Nothing a test sees changes; gc still runs at its thresholds.
"""

from __future__ import annotations

import asyncio
import gc
import os
import sys
from typing import Any

import pytest

@pytest.hookimpl(tryfirst=True)
def pytest_xdist_auto_num_workers(config: pytest.Config) -> int | None:
    """``-n auto`` (pyproject.toml's addopts): three workers a core. Two thirds of a worker's
    time is a wait on a clock (timeouts, paced simulators, subprocesses): with one a core, 2 cores
    averaged 1.16 busy, with two 1.3-1.4 (a third of the cores' time idle); a model of the probe's
    per-test figures (tests/probe.py) gave 190 s at 4 workers (the run: 195 s), 137 s at 6, 118 s
    at 8, where each worker's collection and the CPU contention grow (issue 14: the suite in
    3 minutes). PYTEST_XDIST_AUTO_NUM_WORKERS still decides."""
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return None
    return 3 * len(os.sched_getaffinity(0))


@pytest.hookimpl(trylast=True)
def pytest_collection_finish(session: pytest.Session) -> None:
    """Every test module is imported: what is alive now lives to the end of the worker."""
    gc.collect()
    gc.freeze()


def empty_textual_style_cache() -> None:
    styles_cache = sys.modules.get("textual._styles_cache")  # only where a test imported Textual
    if styles_cache is not None:
        styles_cache.StylesCache.get_inner_outer.cache_clear()


@pytest.fixture(autouse=True)
def _textual_style_cache_emptied() -> Any:
    yield
    empty_textual_style_cache()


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


def _has_work(pump: Any) -> bool:
    """Whether a message pump (the app, a widget) has anything queued or in hand: it is idle only
    when its queue is empty and its loop waits on it (textual/_queue.py: a waiter on ready_event);
    one handling a message, running its idle callbacks, or not started yet has no waiter there."""
    queue = pump._message_queue
    return bool(queue.values) or not queue.ready_event._waiters or bool(pump._next_callbacks)


async def _wait_for_the_busy(self: Any, timeout: float = 30.0) -> bool:
    """``Pilot._wait_for_screen`` (textual 8.2.8, textual/pilot.py), the callback posted only to
    the pumps with work (an idle pump would run it at once)."""
    from textual.pilot import WaitForScreenTimeout

    try:
        screen = self.app.screen
    except Exception:
        return False
    count = 0
    count_zero_event = asyncio.Event()

    def decrement_counter() -> None:
        nonlocal count
        count -= 1
        if count == 0:
            count_zero_event.set()

    for child in (self.app, *screen.walk_children(with_self=True)):
        if _has_work(child) and child.call_later(decrement_counter):
            count += 1
    if count:
        wait_for = [asyncio.create_task(count_zero_event.wait()),
                    asyncio.create_task(self.app._exception_event.wait())]
        _, pending = await asyncio.wait(wait_for, timeout=timeout, return_when=asyncio.FIRST_COMPLETED)
        for task in pending:
            task.cancel()
        if len(wait_for) == len(pending):
            raise WaitForScreenTimeout("Timed out while waiting for widgets to process pending messages.")
        if count > 0:
            return False
    return True


@pytest.fixture(autouse=True)
def _pilot_waits_only_for_the_busy(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    if "snap_compare" in request.fixturenames:
        return
    from textual.pilot import Pilot

    monkeypatch.setattr(Pilot, "_wait_for_screen", _wait_for_the_busy)
