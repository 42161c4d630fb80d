"""Silence and recovery without a restart; control commands with their refusals in words."""

from __future__ import annotations

from textual.widgets import TabbedContent

from hses_tui.sim import SimConfig
from hses_tui.tui.screens.choice import Choice
from hses_tui.tui.screens.dialogs import Confirm
from tui_helpers import Monitor, monitor


def bar(mon: Monitor) -> str:
    return "\n".join(mon.text().splitlines()[:2])


async def test_silent_controller_goes_offline_and_stale_then_recovers(tmp_path):
    async with monitor(tmp_path) as mon:
        panes = mon.app.query_one("#panes", TabbedContent)
        await mon.until(lambda: "ONLINE" in bar(mon) and not panes.has_class("-stale"))
        mon.sim.silent = True
        await mon.until(lambda: "OFFLINE" in bar(mon), timeout=20)
        await mon.until(lambda: "STALE" in bar(mon) and panes.has_class("-stale"))
        assert any(e.kind == "link" and e.text.startswith("OFFLINE") for e in mon.app.events)
        mon.sim.silent = False
        await mon.until(lambda: "ONLINE" in bar(mon) and "STALE" not in bar(mon), timeout=20)
        await mon.until(lambda: not panes.has_class("-stale"))
        assert [e.text.split(":")[0] for e in mon.app.events if e.kind == "link"][-1] == "ONLINE"


async def test_input_stays_responsive_while_the_controller_is_silent(tmp_path):
    async with monitor(tmp_path) as mon:
        mon.sim.silent = True
        await mon.until(lambda: "OFFLINE" in bar(mon), timeout=20)
        for screen in ("variables", "system", "dashboard"):
            await mon.show(screen)  # keys still work: the poll loop never blocks the UI


async def test_alarm_reset_clears_the_controller_alarm(tmp_path):
    def prepare(sim):
        sim.state.set_mode("PLAY", remote=True)
        sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=1)

    async with monitor(tmp_path, prepare=prepare, allow_control=True) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "OUT OF RANGE (ABSO DATA)" in mon.text() and "ALARM" in bar(mon))
        await mon.press("r")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: not mon.sim.state.alarms)
        await mon.until(lambda: "no active alarm" in mon.text() and "ALARM" not in bar(mon))
        assert [c[0] for c in mon.sim.counters.controls] == ["reset"]
        assert any("cleared 4107" in e.text for e in mon.app.events)


async def test_refused_control_shows_the_reason_and_what_to_check(tmp_path):
    async with monitor(tmp_path, allow_control=True) as mon:  # TEACH, command remote off
        await mon.press("o")  # servo power
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: any("refused by the controller" in n for n in mon.notes()))
        note = next(n for n in mon.notes() if "refused by the controller" in n)
        assert "remote" in note.lower() and "Check:" in note and "Traceback" not in note
        assert not mon.sim.state.servo and mon.sim.counters.controls == []
        assert '"result": "refused:' in mon.app.audit.path.read_text()


async def test_hold_select_and_cycle_from_the_dashboard(tmp_path):
    config = SimConfig.demo_preset(motion=False)
    async with monitor(tmp_path, config=config, allow_control=True) as mon:
        await mon.press("h")  # a stop: at once, no dialog (issue 10 item 5)
        await mon.until(lambda: mon.sim.state.hold_command)
        assert not isinstance(mon.app.screen, Confirm)
        await mon.until(lambda: "HOLD (command)" in bar(mon))
        await mon.press("y")  # cycle from a list, nothing to type wrong (issue 11 item 4)
        await mon.until(lambda: isinstance(mon.app.screen, Choice))
        assert [label for label, _ in mon.app.screen.choices] == ["STEP", "1 CYCLE", "AUTO"]
        await mon.until(lambda: mon.app.screen.query_one("#choices").option_count == 3)  # listed
        mon.app.screen.query_one("#choices").highlighted = 0
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.cycle == "STEP")
        await mon.until(lambda: "STEP" in mon.text().splitlines()[1])
