"""Issue 10 item 5: HOLD is always at hand. A file transfer (file port) never blocks HOLD, alarm
reset or reads; Esc cancels it and nothing partial is left; armed, `h` holds at once (its release
asks first); the Dashboard says HOLD ON and how to release it; a command the controller will refuse
in the current state says so first, sends nothing, and is sent only on an explicit "send anyway"."""

from __future__ import annotations

from textual.widgets import DataTable

from hses_tui.sim import Faults, SimConfig
from hses_tui.tui.screens.dialogs import Confirm
from reliability.controller import big_job
from test_tui_files import pick_for_upload
from tui_helpers import monitor


def cell_in_play(sim) -> None:
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True


async def test_hold_alarm_reset_and_reads_go_on_during_a_download_and_esc_cancels_it(tmp_path):
    def prepare(sim):
        cell_in_play(sim)
        sim.state.files.put("BIG.JBI", big_job(200_000))
        sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=1)

    # 16-byte blocks, 5 ms a request: the download would take about a minute; Esc ends it.
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0),
                       prepare=prepare, allow_control=True) as mon:
        client = mon.app.client
        await mon.show("files")
        panel = mon.app.panel("files")
        await mon.until(lambda: "BIG.JBI" in panel.names)
        table = panel.query_one("#file-table", DataTable)
        table.focus()
        table.move_cursor(row=panel.names.index("BIG.JBI"))
        await mon.until(lambda: panel.selected() == "BIG.JBI")
        await mon.press("d")
        await mon.until(lambda: client.transferring)
        # HOLD from the Dashboard: at once, no dialog, while the download runs.
        await mon.show("dashboard")
        await mon.press("h")
        await mon.until(lambda: mon.sim.state.hold_command)
        assert not isinstance(mon.app.screen, Confirm)
        assert client.transferring and mon.sim.counters.controls == [("hold", True)]
        await mon.until(lambda: "HOLD ON (command)" in mon.text() and "press h to release it" in mon.text())
        # Alarm reset (it asks first) and the reads go on, too.
        await mon.show("alarms")
        await mon.press("r")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: not mon.sim.state.alarms)
        read_at = mon.app.session.reading("status").at
        await mon.until(lambda: mon.app.session.reading("status").at > read_at)
        assert client.transferring
        assert not any("still in progress" in n for n in mon.notes())
        # Esc ends the transfer: nothing partial in the download folder.
        await mon.press("escape")
        # The operator's transfer is over; not client.transferring: under load the name files
        # (IONAME.DAT ..., 16-byte blocks here) can still be waiting for the port, and go now.
        await mon.until(lambda: not mon.app.busy)
        await mon.until(lambda: any("cancelled by the operator" in n for n in mon.notes()))
        assert list((tmp_path / "downloads").iterdir()) == []
        assert [c[0] for c in mon.sim.counters.controls] == ["hold", "reset"]


async def test_releasing_hold_asks_first(tmp_path):
    def prepare(sim):
        cell_in_play(sim)
        sim.state.hold_command = True

    async with monitor(tmp_path, prepare=prepare, allow_control=True) as mon:
        await mon.until(lambda: "HOLD ON (command)" in mon.text())
        await mon.press("h")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, Confirm))
        assert mon.sim.state.hold_command and mon.sim.counters.controls == []
        await mon.press("h")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: not mon.sim.state.hold_command)
        await mon.until(lambda: "HOLD ON" not in mon.text())


async def test_the_dashboard_says_how_a_pendant_hold_is_released(tmp_path):
    def prepare(sim):
        cell_in_play(sim)
        sim.state.hold_pendant = True

    async with monitor(tmp_path, prepare=prepare) as mon:
        await mon.until(lambda: "HOLD ON (pendant)" in mon.text())
        assert "release it with the HOLD key on the pendant" in mon.text()


async def test_a_command_the_controller_will_refuse_says_so_and_sends_nothing(tmp_path):
    def prepare(sim):
        sim.state.set_mode("PLAY", remote=True)  # servo OFF: START will be refused (0x2070)

    async with monitor(tmp_path, prepare=prepare, allow_control=True) as mon:
        await mon.until(lambda: "SERVO OFF" in mon.bar())
        def starts_seen() -> int:  # START requests that reached the controller (refused ones)
            return sum(n for (command, _), n in mon.sim.counters.refused.items() if command == 0x86)

        await mon.press("s")  # START
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        dialog = mon.app.screen
        words = " ".join(getattr(dialog.body, "plain", str(dialog.body)).split())
        assert "the controller will refuse it" in dialog.title_text and "Send anyway" in mon.text()
        assert "servo power is OFF" in words and "Nothing has been sent" in words, words
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, Confirm))
        assert mon.sim.counters.controls == [] and starts_seen() == 0  # nothing reached it
        # "Send anyway" sends it once; the controller refuses, and the reason is said.
        await mon.press("s")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: any("refused by the controller" in n for n in mon.notes()))
        assert starts_seen() == 1 and mon.sim.counters.controls == [] and not mon.sim.state.running


async def test_esc_cancels_an_upload_and_the_controller_keeps_no_partial_job(tmp_path):
    local = tmp_path / "downloads" / "BIG.JBI"
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0),
                       prepare=lambda sim: sim.state.set_mode("TEACH", remote=True),  # a YRC1000 loads in TEACH
                       allow_writes=True, allow_control=True) as mon:
        local.write_bytes(big_job(2_000_000))  # 4,000+ blocks of 479 bytes: 20 s or more at 5 ms a block
        client = mon.app.client
        await pick_for_upload(mon, local)
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: client.transferring)
        await mon.press("h")  # HOLD during the upload: at once
        await mon.until(lambda: mon.sim.state.hold_command)
        await mon.press("escape")
        # The operator's transfer is over; not client.transferring: under load the name files
        # (IONAME.DAT ..., 16-byte blocks here) can still be waiting for the port, and go now.
        await mon.until(lambda: not mon.app.busy)
        await mon.until(lambda: any("cancelled by the operator" in n for n in mon.notes()), message=str(mon.notes()))
        assert mon.sim.state.files.get("BIG.JBI") is None, mon.notes()
        assert ("load", "BIG.JBI") not in mon.sim.counters.files
        assert '"target": "file BIG.JBI"' in mon.app.audit.path.read_text()  # the attempt is audited


def _sending(sim, service: int | None = None, name: str = "") -> bool:
    """The simulator is sending a file (a save, ``service``) or a list right now."""
    return any((service is None or s.service == service) and (not name or s.name == name)
               for s in sim.sim.files.sessions.values() if hasattr(s, "service"))


async def test_esc_leaves_the_background_name_files_loading_and_the_names_arrive(tmp_path):
    from hses_tui.context import NAME_FILES

    # 16-byte blocks, 5 ms a request: IONAME.DAT (10 kB) takes 3 s or more.
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0)) as mon:
        # The client's side too, in the same wait: at the end of a file the simulator keeps its
        # session until the last ACK arrives, after the client has finished with it.
        busy = await mon.until(lambda: mon.app.client.transferring and next(
            (f for f in NAME_FILES if _sending(mon.sim, name=f)), None), message="no name file was ever being read")
        assert not mon.app.context.operator_work
        await mon.press("escape")  # the operator leaves a screen: not a word to the names' download
        mon.sim.faults.service_ms = 0.0  # the Esc found it under way: the rest at full speed (issue 14)
        await mon.until(lambda: mon.app.context.report is not None and mon.app.context.report.fresh,
                        timeout=60, message=f"the names never arrived: {mon.app.context.report}")
        assert mon.sim.counters.files.count(("save", busy)) == 1  # read once, to its end
        log = [e.text for e in mon.app.session.events]
        assert not any("cancelled" in line for line in log), log


async def test_esc_cancels_the_operators_file_list_and_the_log_says_which(tmp_path):
    from hses_tui.sim.files import LIST

    # A list that never ends (its blocks again and again, 16 bytes every 5 ms): it is on the port
    # until Esc. A list of 2 s (400 names) was over before the wait below began: going to the
    # screen is a key and two pilot pauses, each up to 1 s while a transfer keeps the process
    # busy (textual/_wait.py), and the list starts with the key. The background's *.DAT list is
    # endless too; the operator's list makes it give way (context.give_way), as any would.
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16, endless_list=True),
                       Faults(service_ms=5.0)) as mon:
        await mon.show("files")
        await mon.until(lambda: mon.app.context.operator_work.startswith("file list")
                        and _sending(mon.sim, LIST), message="the operator's list never went out")
        await mon.press("escape")
        await mon.until(lambda: any(e.text.endswith("file list *.JBI: cancelled by the operator")
                                    for e in mon.app.session.events),
                        message=str([e.text for e in mon.app.session.events]))
        await mon.until(lambda: not mon.app.context.operator_work)
        assert not mon.app.panel("files").names  # a list cut short is not shown as the list
