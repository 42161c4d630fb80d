"""What the operator reads is right (issue 10, item 6): dialogs name what they act on in the
pendant's words (no command numbers: those go to the Log and the audit file), alarm codes and
sub codes as the CLI prints them, the type in words, history categories as the pendant names
them; M560+ refused in the editor before any confirmation; an R variable holding NaN can be
overwritten. Against the simulator over 127.0.0.1.
"""

from __future__ import annotations

import json

from textual.widgets import Select

from hses_tui.protocol import AlarmCategory
from hses_tui.tui.screens.dialogs import Confirm
from hses_tui.tui.screens.editor import VariableEditor
from test_tui_writes import confirm, open_editor, problem, replace_text, writes_sent
from tui_helpers import monitor


def _remote_play(sim) -> None:
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True


def _dialog_text(mon) -> str:
    return " ".join(mon.text().split())


async def test_start_names_the_job_and_its_line_and_no_command_number(tmp_path):
    def prepare(sim):
        _remote_play(sim)
        sim.state.job.job, sim.state.job.line = b"WELD-A01", 4

    async with monitor(tmp_path, prepare=prepare, allow_control=True) as mon:
        await mon.press("s")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        text = _dialog_text(mon)
        assert "START job WELD-A01 at line 4" in text and "0x" not in text
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, Confirm))
        assert mon.sim.counters.controls == []  # cancelled: nothing sent


async def test_alarm_reset_names_the_alarms_and_the_log_and_audit_keep_the_command(tmp_path):
    def prepare(sim):
        _remote_play(sim)
        sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=8, type=3)

    async with monitor(tmp_path, prepare=prepare, allow_control=True) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "OUT OF RANGE (ABSO DATA)" in mon.text())
        await mon.press("r")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        text = _dialog_text(mon)
        assert "RESET the active alarms: 4107 OUT OF RANGE (ABSO DATA)" in text and "0x" not in text
        await mon.click("#ok")
        await mon.until(lambda: [c[0] for c in mon.sim.counters.controls] == ["reset"])
        await mon.until(lambda: mon.app.session.audit.path.exists()
                        and "0x82 instance 1" in mon.app.session.audit.path.read_text())
        [line] = [json.loads(x) for x in mon.app.session.audit.path.read_text().splitlines()]
        assert line["target"] == "alarm reset (0x82 instance 1)" and line["result"] == "ok"
        await mon.show("log")
        await mon.until(lambda: "alarm reset (0x82 instance 1)" in mon.text())
        assert not any("0x82" in n for n in mon.notes())  # the operator's words name no number


async def test_alarm_codes_sub_codes_types_and_categories_read_as_on_the_pendant(tmp_path):
    def prepare(sim):
        sim.state.raise_alarm(20, "CPU COMMUNICATION ERROR", data=0, type=0)
        sim.state.raise_alarm(4321, "MINUS VALUE", data=65535, type=9)
        sim.state.raise_alarm(4107, "OUT OF RANGE", data=8, type=3)

    async with monitor(tmp_path, prepare=prepare) as mon:
        await mon.show("alarms")
        await mon.until(lambda: "MINUS VALUE" in mon.text())
        lines = mon.text().splitlines()
        lines = lines[next(i for i, x in enumerate(lines) if "Active alarms" in x):]  # not the status line
        row = next(x for x in lines if "MINUS VALUE" in x).split()
        assert row[:4] == ["4321", "65535", "[-1]", "number"]  # code and sub code as the CLI prints them
        row = next(x for x in lines if "OUT OF RANGE" in x).split()
        assert row[:4] == ["4107", "8", "[R]", "axes"]  # bit 3: the R axis
        rows = [x.split() for x in lines if "CPU COMMUNICATION" in x]
        assert ["20", "0", "none"] in [r[:3] for r in rows] and not any("0020" in r for r in rows)  # not 0020
        select = mon.app.panel("alarms").query_one("#category", Select)
        for category, words in ((AlarmCategory.MINOR, "minor"), (AlarmCategory.USER_SYSTEM, "user (system)"),
                                (AlarmCategory.USER, "user (user)"), (AlarmCategory.OFFLINE, "off-line"),
                                (AlarmCategory.MAJOR, "major")):
            select.value = category
            await mon.until(lambda: f"History {words}" in mon.text(), message=words)


async def test_the_editor_refuses_a_read_only_register_before_any_confirmation(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        editor = await open_editor(mon, "M600")
        assert "read-only" in str(editor.query_one(".rule").render())
        await replace_text(mon, "#value", "7")
        await mon.press("enter")
        await mon.until(lambda: "read-only" in problem(mon))
        assert isinstance(mon.app.screen, VariableEditor)  # in place: no confirmation was offered
        await mon.press("escape")
        assert writes_sent(mon) == []


async def test_an_r_variable_holding_nan_can_be_overwritten(tmp_path):
    def prepare(sim):
        sim.state.set_variable("R", 4, float("nan"))

    async with monitor(tmp_path, prepare=prepare, allow_writes=True) as mon:
        await open_editor(mon, "R004")
        await replace_text(mon, "#value", "1.5")
        await mon.press("enter")
        await confirm(mon)
        await mon.until(lambda: writes_sent(mon) == [("R004", 1.5)], message="R004 never written")
        await mon.until(lambda: any("(read back)" in n for n in mon.notes()))
        assert not any("meanwhile" in n for n in mon.notes())


async def test_the_pendant_message_dialog_quotes_the_text_it_will_show(tmp_path):
    async with monitor(tmp_path, prepare=_remote_play, allow_control=True) as mon:
        mon.app.action_control("message")
        await mon.until(lambda: type(mon.app.screen).__name__ == "Prompt")
        await mon.type("PART READY")
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert 'Show "PART READY" on the pendant' in _dialog_text(mon)
        await mon.press("escape")
        assert mon.sim.counters.controls == []
