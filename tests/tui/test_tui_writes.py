"""Variable and network-input writes: validation, old -> new confirmation, compare on confirm,
one write only, read-back, audit trail; read-only refuses every write path."""

from __future__ import annotations

import json

from textual.notifications import Notify
from textual.widgets import DataTable, Input

from hses_tui.sim import SimConfig
from hses_tui.tui.screens.dialogs import Confirm, TypedConfirm
from hses_tui.tui.screens.editor import VariableEditor
from test_tui_palette_and_audit import run_command
from tui_helpers import Monitor, monitor


async def open_editor(mon: Monitor, address: str) -> VariableEditor:
    await mon.jump("variables", address)
    table = mon.app.panel("variables").query_one("#var-table", DataTable)
    await mon.until(lambda: table.row_count and str(table.get_row_at(table.cursor_row)[0]) == address)
    await mon.press("e")
    return await mon.until(lambda: isinstance(mon.app.screen, VariableEditor) and mon.app.screen)


async def replace_text(mon: Monitor, widget_id: str, text: str) -> None:
    field = mon.app.screen.query_one(widget_id, Input)
    field.focus()
    await mon.press("home", "ctrl+k")
    await mon.type(text)


async def confirm(mon: Monitor) -> None:
    await mon.until(lambda: isinstance(mon.app.screen, Confirm))
    assert "Cancel" == str(mon.app.focused.label)  # the safe choice has the focus
    await mon.click("#ok")


def problem(mon: Monitor) -> str:
    """The editor's in-place refusal (the dialog shows it below the fields)."""
    return str(mon.app.screen.query_one("#problem").render())


def writes_sent(mon: Monitor) -> list:
    return list(mon.sim.counters.writes)


def audit_lines(mon: Monitor) -> list[dict]:
    path = mon.app.audit.path
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


async def test_edit_a_byte_variable_changes_the_controller_once(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        old = mon.sim.state.b[5]
        new = (old + 7) % 256
        await open_editor(mon, "B005")
        await replace_text(mon, "#value", str(new))
        await mon.press("enter")
        await confirm(mon)
        await mon.until(lambda: mon.sim.state.b[5] == new)
        await mon.until(lambda: any("(read back)" in n for n in mon.notes()))
        assert writes_sent(mon) == [("B005", new)]
        [line] = audit_lines(mon)
        assert line["target"] == "B005" and line["old"] == old and line["new"] == new
        assert line["controller"] == "cell-test" and line["result"] == "ok (read back)" and line["time"]
        await mon.until(lambda: f"B005 {new}" in " ".join(mon.text().split()))  # a Name column may sit between
        await mon.show("log")
        await mon.until(lambda: f"B005: {old} -> {new}: ok (read back)" in mon.text())


async def test_confirmation_shows_old_and_new(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        old = mon.sim.state.i[3]
        await open_editor(mon, "I003")
        await replace_text(mon, "#value", "-1234")
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        text = mon.text()
        assert f"I003:  {old}  ->  -1234" in text
        await mon.press("escape")  # cancel: nothing is written
        await mon.until(lambda: not isinstance(mon.app.screen, Confirm))
        assert writes_sent(mon) == [] and mon.sim.state.i[3] == old


async def test_invalid_input_is_refused_in_place_and_nothing_is_sent(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        old = mon.sim.state.b[2]
        await open_editor(mon, "B002")
        for bad, words in (("300", "0..255"), ("abc", "not a whole number"), ("-1", "0..255")):
            await replace_text(mon, "#value", bad)
            await mon.press("enter")
            await mon.until(lambda: words in problem(mon) and "Nothing was sent" in problem(mon))
            assert isinstance(mon.app.screen, VariableEditor)
        await mon.press("escape")
        await open_editor(mon, "S001")
        await replace_text(mon, "#value", "X" * 33)  # S is 32 bytes on this YRC1000 (probed)
        await mon.press("enter")
        await mon.until(lambda: "is 33 bytes in cp932; the field holds 32" in problem(mon))
        await mon.press("escape")
        assert writes_sent(mon) == [] and mon.sim.state.b[2] == old
        assert audit_lines(mon) == []


async def test_compare_on_confirm_notices_a_change_by_someone_else(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        old = mon.sim.state.d[4]
        await open_editor(mon, "D004")
        await replace_text(mon, "#value", "42")
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        mon.sim.state.set_variable("D", 4, old + 1)  # a second client changes it meanwhile
        await mon.click("#ok")
        await mon.until(lambda: any("changed on the controller meanwhile" in n for n in mon.notes()))
        assert mon.sim.state.d[4] == old + 1 and writes_sent(mon) == []
        [line] = audit_lines(mon)
        assert line["result"].startswith("not written: changed meanwhile")


async def test_edit_real_string_and_position(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await open_editor(mon, "R001")
        # one pair of brackets: the description's own ("(real (32-bit float))" before)
        assert "Edit R001 · real (32-bit float)" in mon.text(), mon.text()
        await replace_text(mon, "#value", "2.5")
        await mon.press("enter")
        await confirm(mon)
        await mon.until(lambda: mon.sim.state.r[1] == 2.5)

        await open_editor(mon, "S002")
        await replace_text(mon, "#value", "NIGHT SHIFT")
        await mon.press("enter")
        await confirm(mon)
        await mon.until(lambda: mon.sim.state.s[2] == b"NIGHT SHIFT")

        before = mon.sim.state.p[0]
        await open_editor(mon, "P000")
        await replace_text(mon, "#axis0", "12345")
        await mon.click("#ok")
        await confirm(mon)
        await mon.until(lambda: mon.sim.state.p[0] != before)
        assert mon.sim.state.p[0][5] == 12345 and mon.sim.state.p[0][6:] == before[6:]
        assert [w[0] for w in writes_sent(mon)] == ["R001", "S002", "P000"]


async def test_position_field_validation(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await open_editor(mon, "P001")  # a cartesian one: mm and degrees
        await replace_text(mon, "#tool", "99")
        await mon.click("#ok")
        await mon.until(lambda: "tool: 99 is outside 0..63" in problem(mon))
        await replace_text(mon, "#tool", "0")
        await replace_text(mon, "#axis0", "12,5")
        await mon.click("#ok")
        await mon.until(lambda: "X: '12,5' is not a number" in problem(mon))  # fields named by frame
        assert "write it with a decimal point, such as 12.5" in problem(mon)  # what to do instead
        await replace_text(mon, "#axis0", "12.5")
        await replace_text(mon, "#figure", "4.5")
        await mon.click("#ok")
        await mon.until(lambda: "figure: '4.5' is not a whole number" in problem(mon))
        assert "type one without a decimal point" in problem(mon)
        await mon.press("escape")
        assert writes_sent(mon) == []


async def test_network_input_toggle_when_writes_allowed(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.show("io")
        select = mon.app.panel("io").query_one("#area")
        select.focus()
        await mon.press("enter", "down", "down", "down", "enter")  # network input
        await mon.until(lambda: "#27010-17" in mon.text())
        table = mon.app.panel("io").query_one("#io-table", DataTable)
        table.focus()
        await mon.press("right", "right", "right", "right", "right")  # column of bit 2
        await mon.press("t")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert "#27012: OFF -> ON" in mon.text(), mon.text()
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.get_variable("IO", 2701) == 0b100)
        assert writes_sent(mon) == [("IO2701", 4)]


async def test_read_only_refuses_every_write_path(tmp_path):
    async with monitor(tmp_path, config=SimConfig.demo_preset(motion=False)) as mon:
        state = mon.sim.state
        before_b = list(state.b)
        # Variables: the editor does not even open.
        await mon.show("variables")
        table = mon.app.panel("variables").query_one("#var-table", DataTable)
        await mon.until(lambda: table.row_count > 0)
        await mon.press("e")
        # I/O: network input toggle.
        await mon.show("io")
        mon.app.panel("io").query_one("#area").focus()
        await mon.press("enter", "down", "down", "down", "enter")
        await mon.until(lambda: "#27010-17" in mon.text())
        mon.app.panel("io").query_one("#io-table", DataTable).focus()
        await mon.press("right", "right", "right", "t")
        # Files: upload, delete.
        await mon.show("files")
        await mon.until(lambda: mon.app.panel("files").names)
        await mon.press("u", "x")
        # Control: alarm reset, error cancel, hold, servo, cycle, select, start; and the palette's message.
        await mon.show("alarms")
        await mon.press("r", "c")
        await mon.show("dashboard")
        await mon.press("h", "o", "y", "j", "s")
        mon.app.action_control("message")
        await mon.pilot.pause()
        assert not isinstance(mon.app.screen, (Confirm, TypedConfirm, VariableEditor))
        refusals = [n for n in mon.notes() if "refused, the app is read-only" in n]
        refused = [n.split(": refused")[0] for n in refusals]
        assert refused[0].startswith("write B0") and refused[1] == "toggle #27010"
        assert refused[2:] == ["upload", f"delete {mon.app.panel('files').names[0]}", "alarm reset", "error cancel",
                               "HOLD", "servo power", "cycle", "job select", "job START", "pendant message"]
        assert all("Nothing was sent" in n for n in refusals)
        counters = mon.sim.counters
        # Downloads (the name files, a job's preview) are reads; nothing was loaded or deleted.
        assert counters.writes == [] and counters.controls == [] and \
            [f for f in counters.files if f[0] != "save"] == []
        assert state.b == before_b
        assert "READ-ONLY" in mon.text().splitlines()[0]


async def test_arming_writes_in_the_app_after_a_confirmation(tmp_path):
    async with monitor(tmp_path) as mon:
        await run_command(mon, "Arm writes")
        await confirm(mon)
        await mon.until(lambda: "WRITES" in mon.text().splitlines()[0])
        assert mon.app.client.permissions.writes and not mon.app.client.permissions.control
        await open_editor(mon, "B010")
        await replace_text(mon, "#value", "9")
        await mon.press("enter")
        await confirm(mon)
        await mon.until(lambda: mon.sim.state.b[10] == 9)
        # Disarm again: no confirmation needed to become safer.
        mon.app.arm("writes")
        await mon.until(lambda: "READ-ONLY" in mon.text().splitlines()[0])


async def test_a_lost_write_answer_is_outcome_unknown_and_never_resent(tmp_path):
    async with monitor(tmp_path, allow_writes=True, timeout=0.2, retries=1) as mon:
        simulator = mon.sim.sim
        answer = simulator.handle_robot

        def lose_write_answers(datagram, addr=("127.0.0.1", 0)):
            answers = answer(datagram, addr)  # the controller executes the write ...
            if datagram[24:26] == b"\x7a\x00" and datagram[29] == 0x10:
                return []  # ... and its answer is lost on the way back
            return answers

        simulator.handle_robot = lose_write_answers  # fault injection in the simulator, not the app
        old = mon.sim.state.b[5]
        new = (old + 9) % 256
        await open_editor(mon, "B005")
        await replace_text(mon, "#value", str(new))
        await mon.press("enter")
        await confirm(mon)
        toasts = lambda: [m.notification for m in mon.messages if isinstance(m, Notify)]  # noqa: E731
        await mon.until(lambda: any(t.title == "Outcome unknown" for t in toasts()),
                        message="the lost answer was not reported as outcome unknown")
        [toast] = [t for t in toasts() if t.title == "Outcome unknown"]
        assert "B005" in toast.message and "outcome is unknown" in toast.message and "not repeated" in toast.message
        assert mon.sim.state.b[5] == new  # it was applied ...
        assert writes_sent(mon) == [("B005", new)]  # ... exactly once: the app did not resend it
        [line] = audit_lines(mon)
        assert line["target"] == "B005" and "unknown" in line["result"].lower()
