"""The app's start styles the Dashboard for the terminal's size once (issue 14: every start's CPU).

Each change of the Dashboard's classes restyles its whole tree (30 widgets, 5-7 ms of CPU a
time). The size is known when the Dashboard mounts: its size classes and the lower panel's are
set then, together, and the first resize finds nothing to change (it set them a second time
before, at every start below 118 columns).
"""

from __future__ import annotations

import pytest

from hses_tui.tui.screens.dashboard import Dashboard
from tui_helpers import monitor


@pytest.mark.parametrize("size", [(80, 24), (100, 30)])
async def test_the_dashboard_gets_its_classes_for_the_size_in_one_restyle(tmp_path, monkeypatch, size):
    changes: list[set[str]] = []
    set_classes = Dashboard.set_classes

    def counted(self, classes):
        before = set(self.classes)
        result = set_classes(self, classes)
        if set(self.classes) != before:
            changes.append(set(self.classes) ^ before)
        return result

    monkeypatch.setattr(Dashboard, "set_classes", counted)
    async with monitor(tmp_path, size=size) as mon:
        await mon.until(lambda: "ONLINE" in mon.bar())
        dashboard = mon.app.built("dashboard")
        assert {"-narrow", "-lower-trends"} <= set(dashboard.classes), dashboard.classes
        assert len(changes) == 1, changes  # -narrow, -short or not, -lower-trends: all at once
