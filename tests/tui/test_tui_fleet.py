"""The fleet view (issue 13 item 1): the real FleetApp under pilot over several real simulators on
loopback. Overview order and cells, an alarm raised while it is shown, drill down and back, an
offline controller that slows nobody, arming one controller at a time, the demo fleet."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any, AsyncIterator

from sim_helpers import running_sim
from textual.widgets import Input

from hses_tui.fleet import FLEET_JOB
from hses_tui.protocol import Status
from hses_tui.sim import RunningSimulator, SimConfig
from hses_tui.tui.fleet import FleetApp
from hses_tui.tui.messages import StatusUpdated
from hses_tui.tui.screens.dialogs import Confirm
from test_tui_palette_and_audit import run_command
from tui_helpers import Monitor, settings_for

STATUS = (0x72, 0x01)
POSITION = (0x75, 0x01)
JOB = (0x73, 0x01)


@contextlib.asynccontextmanager
async def fleet_monitor(tmp_path: Path, configs: list[SimConfig], size: tuple[int, int] = (130, 30),
                        **overrides: Any) -> AsyncIterator[tuple[Monitor, list[RunningSimulator]]]:
    async with contextlib.AsyncExitStack() as stack:
        sims = [await stack.enter_async_context(running_sim(c)) for c in configs]
        settings = [settings_for(sim, tmp_path, name=f"cell-{n + 1}", **overrides) for n, sim in enumerate(sims)]
        app = FleetApp(settings)
        messages: list[Any] = []
        async with app.run_test(size=size, message_hook=messages.append) as pilot:
            mon = Monitor(app, pilot, sims[0], messages)
            await mon.until(lambda: app.fleet is not None and all(m.client is not None for m in app.fleet.members),
                            message="the fleet never opened")
            yield mon, sims


def order(mon: Monitor) -> list[str]:
    """The controllers as the overview lists them, top to bottom."""
    table = mon.app.overview.table
    return [str(key.value) for key in table.rows]


def row(mon: Monitor, name: str) -> str:
    """The screen line that shows controller ``name``."""
    return next((line for line in mon.text().splitlines() if line.strip().startswith(name)), "")


async def open_controller(mon: Monitor, name: str) -> None:
    """Highlight ``name`` in the overview and press Enter, as an operator does."""
    mon.app.overview.highlight(name)
    mon.app.overview.focus_main()
    await mon.press("enter")
    await mon.until(lambda: mon.app.overview_shown is False and name in mon.bar().splitlines()[0],
                    message=f"{name} did not open")


def served(sim: RunningSimulator, command: tuple[int, int]) -> int:
    return sim.sim.counters.executed[command]


async def test_the_overview_lists_alarms_and_offline_first_and_an_alarm_raised_moves_up(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 3) as (mon, sims):
        sims[1].sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2)
        sims[2].silent = True  # cell-3 answers nothing
        await mon.until(lambda: "4107 OUT OF RANGE" in row(mon, "cell-2") and "OFFLINE" in row(mon, "cell-3"))
        assert order(mon) == ["cell-2", "cell-3", "cell-1"]
        assert "ONLINE" in row(mon, "cell-1") and "TEACH" in row(mon, "cell-1")
        assert "3 controllers: 1 in alarm, 1 offline, 1 fine" in mon.text()
        # Raised while the overview is shown: cell-1 shows it and moves up with the alarms.
        sims[0].sim.state.raise_alarm(1234, "FLEET TEST ALARM", data=1)
        await mon.until(lambda: "1234 FLEET TEST ALARM" in row(mon, "cell-1"))
        await mon.until(lambda: order(mon) == ["cell-1", "cell-2", "cell-3"])
        assert "2 in alarm" in mon.text()


async def test_the_offline_controller_keeps_its_last_values_marked_as_old(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2) as (mon, sims):
        sims[1].sim.state.set_mode("PLAY", remote=True)
        await mon.until(lambda: "ONLINE" in row(mon, "cell-2") and "PLAY REMOTE" in row(mon, "cell-2"))
        sims[1].silent = True
        # Its line still says PLAY REMOTE (the last status read), and says that this is old.
        await mon.until(lambda: "OFFLINE" in row(mon, "cell-2") and " s " in row(mon, "cell-2").split("OFFLINE")[1][:6])
        assert "PLAY REMOTE" in row(mon, "cell-2")
        member = mon.app.fleet.member("cell-2")
        assert member.row().stale
        sims[1].silent = False
        await mon.until(lambda: "ONLINE" in row(mon, "cell-2"))


async def test_one_controller_offline_never_slows_the_others(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 3, timeout=0.3, retries=2) as (mon, sims):
        await mon.until(lambda: all("ONLINE" in row(mon, f"cell-{n}") for n in (1, 2, 3)))
        sims[2].silent = True
        silent = mon.app.fleet.member("cell-3").client
        await mon.until(lambda: silent.stats.timeouts >= 1)
        before = [served(s, STATUS) for s in sims[:2]]
        timeouts = silent.stats.timeouts
        # While cell-3 makes 6 more attempts (0.3 s each, three to a read), the others poll on.
        await mon.until(lambda: silent.stats.timeouts >= timeouts + 6, timeout=30)
        rounds = [served(s, STATUS) - b for s, b in zip(sims[:2], before)]
        # Polled one after the other they would do about 2 rounds (one per cell-3 round); each on
        # its own task they do one every 0.25 s interval: about 8 in the same time.
        assert min(rounds) >= 5, rounds
        assert "ONLINE" in row(mon, "cell-1") and "ONLINE" in row(mon, "cell-2")
        assert not mon.app.fleet.member("cell-1").session.stale("status")


async def test_enter_opens_a_controllers_screens_and_0_goes_back(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2) as (mon, sims):
        await mon.until(lambda: all("ONLINE" in row(mon, f"cell-{n}") for n in (1, 2)))
        table = mon.app.overview.table
        table.focus()
        table.move_cursor(row=order(mon).index("cell-2"))
        await mon.press("enter")
        await mon.until(lambda: mon.app.overview_shown is False and "cell-2" in mon.bar().splitlines()[0])
        assert mon.app.session is mon.app.fleet.member("cell-2").session
        assert mon.app.client is mon.app.fleet.member("cell-2").client
        # Every screen of the one-controller app, for this controller: its positions are read.
        await mon.until(lambda: served(sims[1], POSITION) > 0)
        assert served(sims[0], POSITION) == 0  # the other one is only in the overview
        await mon.show("alarms")
        await mon.show("dashboard")
        await mon.until(lambda: "READ-ONLY" in mon.bar() and "0 fleet" in mon.bar())
        # An alarm raised on the other controller meanwhile: a notice, and the bar counts it.
        sims[0].sim.state.raise_alarm(1234, "FLEET TEST ALARM", data=1)
        await mon.until(lambda: any("cell-1: alarm 1234 FLEET TEST ALARM" in n for n in mon.notes()))
        await mon.until(lambda: "1 other in alarm" in mon.bar())
        # While a write holds its slot, the controller stays open (its flow would finish on another).
        mon.app.session.slots.take("write", "write B005")
        await mon.press("0")
        assert not mon.app.overview_shown and any("Wait: write B005" in n for n in mon.notes())
        mon.app.session.slots.give("write")
        await mon.press("0")
        await mon.until(lambda: mon.app.overview_shown and "cell-2" in row(mon, "cell-2"))
        assert mon.app.overview.highlighted == "cell-2"
        # Back in the overview, cell-2 reads what the overview shows only: no more positions.
        positions = served(sims[1], POSITION)
        status = served(sims[1], STATUS)
        await mon.until(lambda: served(sims[1], STATUS) >= status + 4)
        assert served(sims[1], POSITION) == positions
        assert FLEET_JOB in mon.app.fleet.member("cell-2").session.poller.reads


async def test_the_screens_of_the_controller_opened_never_show_another_ones_data(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2) as (mon, sims):
        sims[1].sim.state.set_mode("PLAY", remote=True)
        await mon.until(lambda: "TEACH" in row(mon, "cell-1") and "PLAY" in row(mon, "cell-2"))
        await open_controller(mon, "cell-1")
        await mon.until(lambda: "TEACH" in mon.bar().splitlines()[1])
        await mon.press("0")
        await mon.until(lambda: mon.app.overview_shown)
        first = mon.app.fleet.member("cell-1").session
        await open_controller(mon, "cell-2")
        await mon.until(lambda: "PLAY REMOTE" in mon.bar().splitlines()[1])
        mon.app.session.pause(True)  # nothing newer from cell-2 arrives to paint over what follows
        await mon.until(lambda: mon.app.session.poller.paused)
        # A status that cell-1's session posted just before the switch arrives now: dropped.
        stray = StatusUpdated(Status.from_flags(teach=True, alarm=True), 1.0)
        mon.app._posting = first
        mon.app.post_message(stray)
        mon.app._posting = None
        await mon.until(lambda: stray in mon.messages)  # it arrived (and was handled or dropped)
        await mon.pilot.pause()
        assert "TEACH" not in mon.bar() and "ALARM" not in mon.bar() and "cell-2" in mon.bar()


async def arm_from_palette(mon: Monitor, kind: str) -> Confirm:
    await run_command(mon, f"Arm {kind}")
    return await mon.until(lambda: isinstance(mon.app.screen, Confirm) and mon.app.screen)


async def test_arming_applies_to_one_controller_at_a_time(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2) as (mon, sims):
        await mon.until(lambda: all("ONLINE" in row(mon, f"cell-{n}") for n in (1, 2)))
        one, two = mon.app.fleet.member("cell-1"), mon.app.fleet.member("cell-2")
        await open_controller(mon, "cell-1")
        dialog = await arm_from_palette(mon, "writes")
        assert "on cell-1" in dialog.title_text
        await mon.click("#ok")
        await mon.until(lambda: "WRITES" in mon.bar().splitlines()[0] and "cell-1" in mon.bar().splitlines()[0])
        assert one.client.permissions.writes and not two.client.permissions.writes
        await mon.press("0")
        await mon.until(lambda: "Armed: writes on cell-1" in mon.text() and "[WRITES]" in row(mon, "cell-1"))
        await open_controller(mon, "cell-2")
        await mon.until(lambda: "READ-ONLY" in mon.bar().splitlines()[0])
        dialog = await arm_from_palette(mon, "control")
        assert "disarms writes on cell-1" in dialog.body.plain
        await mon.click("#ok")
        await mon.until(lambda: "CONTROL" in mon.bar().splitlines()[0])
        assert two.client.permissions.control and not two.client.permissions.writes
        assert not one.client.permissions.writes and not one.client.permissions.control
        await mon.press("0")
        await mon.until(lambda: "Armed: control on cell-2" in mon.text())
        # In the overview no controller's action is there to be taken (nothing hidden is armed).
        assert mon.app.check_action("control", ("reset",)) is False
        assert mon.app.check_action("show", ("alarms",)) is False


async def test_the_filter_keeps_the_lines_that_match(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 3) as (mon, sims):
        sims[1].sim.state.set_mode("PLAY", remote=True)
        await mon.until(lambda: "PLAY" in row(mon, "cell-2") and "TEACH" in row(mon, "cell-3"))
        await mon.press("slash")
        assert isinstance(mon.app.focused, Input)
        await mon.type("play")
        await mon.until(lambda: order(mon) == ["cell-2"] and "1 shown" in mon.text())
        await mon.press("escape")
        await mon.until(lambda: len(order(mon)) == 3)


async def test_the_demo_fleet_has_an_alarm_an_offline_one_and_one_in_teach(tmp_path):
    from hses_tui.config import Settings

    settings = Settings(demo=True, interval=0.25, timeout=0.2, retries=1, log_dir=tmp_path / "log",
                        download_dir=tmp_path)
    app = FleetApp([settings], demo=5)
    async with app.run_test(size=(130, 30)) as pilot:
        mon = Monitor(app, pilot, sim=None)  # type: ignore[arg-type]
        await mon.until(lambda: "1 in alarm, 1 offline" in mon.text() and "TEACH" in mon.text()
                        and "4107" in row(mon, "demo-02"))
        text = mon.text()
        assert "OFFLINE" in row(mon, "demo-03") and "OUT OF RANGE" in text
        models = {m.sim.config.model for m in app.fleet.members}
        assert len(models) == 5
        assert order(mon)[:2] == ["demo-02 YRC1000MICRO", "demo-03 DX200"]
    assert all(m.server is not None for m in app.fleet.members)


async def test_a_controller_that_cannot_be_opened_says_why_and_the_palette_opens_the_others(tmp_path):
    from hses_tui.config import Settings

    async with running_sim(SimConfig(motion=False)) as sim:
        good = settings_for(sim, tmp_path, name="cell-1")
        bad = Settings(name="cell-x", host="nosuch.invalid", timeout=0.2, retries=1, interval=0.25,
                       log_dir=tmp_path / "log", download_dir=tmp_path)
        app = FleetApp([good, bad])
        messages: list[Any] = []
        async with app.run_test(size=(130, 30), message_hook=messages.append) as pilot:
            mon = Monitor(app, pilot, sim, messages)
            await mon.until(lambda: "NOT OPENED" in row(mon, "cell-x") and "ONLINE" in row(mon, "cell-1"))
            assert "cannot open the connection to" in row(mon, "cell-x") and "nosuch.invalid" in mon.text()
            await open_controller_refused(mon, "cell-x")
            await run_command(mon, "Open cell-1")
            await mon.until(lambda: not app.overview_shown and "cell-1" in mon.bar().splitlines()[0])


async def open_controller_refused(mon: Monitor, name: str) -> None:
    mon.app.overview.highlight(name)
    mon.app.overview.focus_main()
    await mon.press("enter")
    await mon.until(lambda: any("cannot open the connection" in n for n in mon.notes()))
    assert mon.app.overview_shown


async def test_at_80_columns_the_newest_alarm_is_on_screen(tmp_path):
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2, size=(80, 24)) as (mon, sims):
        sims[1].sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2)
        await mon.until(lambda: "4107 OUT OF RANGE" in row(mon, "cell-2"))
        assert order(mon)[0] == "cell-2"
        assert all(len(line) <= 80 for line in mon.text().splitlines())
        await mon.app.run_action("fleet")  # Esc with an empty filter: nothing happens
        assert mon.app.overview_shown


async def test_at_80_columns_the_bar_says_another_is_in_alarm_beside_this_ones_alarm(tmp_path):
    """The bar's fleet hint ("0 fleet: 1 other in alarm") came after this controller's alarm on
    the state line, and at 80 columns it was cut to "0": it is on the link line now, whole, in
    fewer words; with no room there (a long name), back on the state line."""
    async with fleet_monitor(tmp_path, [SimConfig(motion=False)] * 2, size=(80, 24)) as (mon, sims):
        sims[0].sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2)
        sims[1].sim.state.raise_alarm(1377, "SERVO POWER SUPPLY ERROR", data=1)
        await mon.until(lambda: "1377" in row(mon, "cell-2") and "4107" in row(mon, "cell-1"))
        await open_controller(mon, "cell-2")
        await mon.until(lambda: "1377 SERVO POWER SUPPLY" in mon.bar(), message=mon.bar())
        await mon.until(lambda: "0: 1 other in alarm" in mon.bar().splitlines()[0], message=mon.bar())
        assert all(len(line) <= 80 for line in mon.bar().splitlines())
        bar = mon.app.bar
        bar.change(name="cell-2 of the north press line, robot 2")  # no room left on the link line
        await mon.until(lambda: "0: 1 other in alarm" in mon.bar().splitlines()[1], message=mon.bar())
