"""An upload whose //NAME line names another job than its file name (TEST inside TEST.OLD.JBI):
a controller files a loaded job by that name, so the upload may land as, and replace, the job it
names. The confirmation says so, and asks for the typed name when that job exists (tryout: it
was confirmed "as TEST.OLD.JBI" with a plain Upload button). Real app, simulator's files."""

from __future__ import annotations

from textual.widgets import Static

from hses_tui.context import inner_name
from hses_tui.tui.screens.dialogs import Confirm, TypedConfirm
from test_tui_files import pick_for_upload
from tui_helpers import monitor

JOB = (b"/JOB\r\n//NAME %s\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\n///DATE 2024/05/14 10:00\r\n"
       b"///ATTR SC,RW\r\n///GROUP1 RB1\r\nNOP\r\nEND\r\n")


def test_the_name_inside_a_job_file_is_found_only_when_it_differs() -> None:
    assert inner_name("TEST.OLD.JBI", JOB % b"TEST") == "TEST"
    assert inner_name("MY JOB.JBI", JOB % b"TEST") == "TEST"
    assert inner_name("test.jbi", JOB % b"TEST") is None  # the same name, any case
    assert inner_name("TEST.DAT", JOB % b"OTHER") is None  # not a job file
    assert inner_name("TEST.JBI", b"not a job at all") is None
    assert inner_name("A.JBI", b"/JOB\r\n//INST\r\n//NAME LATE\r\n") is None  # //NAME only in the header


async def _upload(mon, local) -> None:
    await pick_for_upload(mon, local)
    await mon.until(lambda: isinstance(mon.app.screen, (Confirm, TypedConfirm)))


async def test_an_upload_naming_an_existing_job_inside_asks_for_the_typed_name(tmp_path):
    local = tmp_path / "downloads" / "TEST.OLD.JBI"
    async with monitor(tmp_path, allow_writes=True, size=(100, 30)) as mon:
        local.write_bytes(JOB % b"TEST")
        await _upload(mon, local)
        assert isinstance(mon.app.screen, TypedConfirm), mon.text()
        said = " ".join(str(static.render()) for static in mon.app.screen.query(Static))
        assert "Its //NAME line says TEST: the controller may store it as job TEST, replacing TEST.JBI." in said, said
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, (Confirm, TypedConfirm)))
        assert ("load", "TEST.OLD.JBI") not in mon.sim.counters.files  # nothing sent


async def test_an_upload_whose_name_inside_is_its_own_says_nothing_more(tmp_path):
    local = tmp_path / "downloads" / "NEWJOB.JBI"
    async with monitor(tmp_path, allow_writes=True, size=(100, 30)) as mon:
        local.write_bytes(JOB % b"NEWJOB")
        await _upload(mon, local)
        assert not isinstance(mon.app.screen, TypedConfirm) and "//NAME line" not in mon.text()
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.files.get("NEWJOB.JBI") == JOB % b"NEWJOB")
