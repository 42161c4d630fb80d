"""--demo: the simulator runs inside the app's process on free loopback ports, and the cell moves."""

from __future__ import annotations

from hses_tui.config import Settings
from hses_tui.tui.app import HsesApp
from hses_tui.tui.widgets.lines import LineTable
from tui_helpers import Monitor


async def test_demo_starts_an_in_process_simulator_with_moving_axes(tmp_path):
    settings = Settings(demo=True, interval=0.2, log_dir=tmp_path / "log", download_dir=tmp_path)
    app = HsesApp(settings)
    async with app.run_test(size=(100, 30)) as pilot:
        mon = Monitor(app, pilot, sim=None)  # type: ignore[arg-type]
        await mon.until(lambda: "ONLINE" in mon.text().splitlines()[0])
        host = app.client.config.host
        assert host == "127.0.0.1" and app.client.config.robot_port not in (10040, 0)
        assert "in-process simulator" in mon.text().splitlines()[0]
        assert "PLAY REMOTE" in mon.text().splitlines()[1] and "RUNNING" in mon.text().splitlines()[1]
        axes = app.panel("dashboard").query_one("#axes", LineTable)
        await mon.until(lambda: axes.row_count >= 6)
        first = axes.row(0)[1]
        await mon.until(lambda: axes.row(0)[1] != first, message="the axes do not move")
    assert app.sim is not None  # the in-process simulator the monitor talked to
