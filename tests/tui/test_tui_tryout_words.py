"""Four wording and layout defects from the 2026-12-15 tryout, each on the real app against the
simulator: a confirmation cancelled by Enter on its focused Cancel said nothing (the operator saw
"nothing happened"); a job preview ended by Esc said it stopped "for your file work"; the job
listing's header broke "line 3 of 13" after "line"; the I/O header read "1-15 of 1-512" (now "bytes 1-15 in 1-512")."""

from __future__ import annotations

from textual.widgets import DataTable

from hses_tui.sim import Faults, SimConfig
from hses_tui.tui.screens.dialogs import Confirm, TypedConfirm
from hses_tui.tui.widgets.job_listing import JobListingView
from reliability.controller import big_job
from test_tui_files import select_file
from test_tui_writes import open_editor, replace_text, writes_sent
from tui_helpers import Monitor, monitor


def logged(mon: Monitor) -> list[str]:
    return [e.text for e in mon.app.session.events]


async def _confirm_write(mon: Monitor, address: str, value: str) -> None:
    await open_editor(mon, address)
    await replace_text(mon, "#value", value)
    await mon.press("enter")
    await mon.until(lambda: isinstance(mon.app.screen, Confirm))
    assert str(mon.app.focused.label) == "Cancel"  # still the safe choice


# ---------------------------------------------------------------- 1. a cancelled confirmation is said
async def test_enter_on_a_write_confirmation_cancels_and_says_so(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        old = mon.sim.state.b[5]
        await _confirm_write(mon, "B005", str((old + 7) % 256))
        assert "Tab then Enter: Write." in mon.text()  # the dialog says which key confirms
        await mon.press("enter")  # on Cancel
        await mon.until(lambda: not isinstance(mon.app.screen, Confirm))
        await mon.until(lambda: "Write B005: cancelled, nothing sent" in mon.notes())
        assert logged(mon).count("Write B005: cancelled, nothing sent") == 1
        assert writes_sent(mon) == [] and mon.sim.state.b[5] == old


async def test_the_hint_is_true_tab_then_enter_writes_once(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        new = (mon.sim.state.b[6] + 3) % 256
        await _confirm_write(mon, "B006", str(new))
        await mon.press("tab")
        await mon.until(lambda: str(mon.app.focused.label) == "Write")
        await mon.press("enter")
        await mon.until(lambda: mon.sim.state.b[6] == new)
        assert writes_sent(mon) == [("B006", new)]
        assert not any("cancelled" in line for line in logged(mon))


async def test_esc_on_a_delete_says_nothing_was_sent(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await select_file(mon, "TEST.JBI")
        await mon.press("x")
        await mon.until(lambda: isinstance(mon.app.screen, TypedConfirm))
        await mon.press("escape")
        await mon.until(lambda: "Delete TEST.JBI: cancelled, nothing sent" in mon.notes())
        assert "TEST.JBI" in mon.sim.state.files.names() and not any(
            op == "delete" for op, _ in mon.sim.counters.files)


async def test_a_refused_control_cancelled_is_said_once(tmp_path):
    async with monitor(tmp_path, allow_control=True) as mon:  # TEACH: servo power would be refused
        await mon.press("o")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.press("enter")  # on Cancel
        await mon.until(lambda: any(n.startswith("servo power: not sent (the controller would refuse")
                                    for n in mon.notes()))
        assert len([line for line in logged(mon) if line.startswith("servo power: not sent")]) == 1
        assert mon.sim.counters.controls == []


# ---------------------------------------------------------------- 2. a preview ended by Esc
def _slow_big_job(sim) -> None:
    sim.state.files.put("BIG.JBI", big_job(60_000))


async def _preview_on_the_port(mon: Monitor, faults: Faults) -> str:
    await mon.show("files")
    panel = mon.app.panel("files")
    await mon.until(lambda: "BIG.JBI" in panel.names and not mon.app.context.operator_work)
    faults.service_ms = 20.0  # about 1000 blocks of 64 bytes: 20 s or more; Esc ends it
    table = panel.query_one("#file-table", DataTable)
    table.focus()
    table.move_cursor(row=panel.names.index("BIG.JBI"))
    await mon.until(lambda: mon.app.context.operator_work == "preview BIG.JBI",
                    message="the preview never went out")
    return "BIG.JBI"


def _preview_info(mon: Monitor) -> str:
    return str(mon.app.panel("files").query_one("#preview-info").content)


async def test_esc_on_a_preview_says_preview_cancelled(tmp_path):
    faults = Faults()
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=64), faults,
                       prepare=_slow_big_job) as mon:
        await _preview_on_the_port(mon, faults)
        await mon.press("escape")
        await mon.until(lambda: "BIG.JBI: preview cancelled" in _preview_info(mon), message=_preview_info(mon))
        assert "file work" not in _preview_info(mon)


async def test_a_preview_giving_way_to_a_download_says_so(tmp_path):
    faults = Faults()
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=64), faults,
                       prepare=_slow_big_job) as mon:
        await _preview_on_the_port(mon, faults)
        faults.service_ms = 0.0
        mon.app.download_file("TEST.JBI")  # what d does on another row: the operator's own transfer
        await mon.until(lambda: "BIG.JBI: preview stopped for your file work" in _preview_info(mon),
                        message=_preview_info(mon))
        await mon.until(lambda: (tmp_path / "downloads" / "TEST.JBI").exists())


# ---------------------------------------------------------------- 3. the job listing's header
async def test_the_job_header_breaks_only_between_whole_phrases_at_120x40(tmp_path):
    config = SimConfig.demo_preset(motion=False)
    async with monitor(tmp_path, config, size=(120, 40)) as mon:
        view = mon.app.panel("dashboard").query_one(JobListingView)
        await mon.until(lambda: view._name == "MASTER" and view._job is not None)
        mon.sim.state.job.job, mon.sim.state.job.line = b"WELD-A01", 3  # called from MASTER (its line 2)
        await mon.until(lambda: view._name == "WELD-A01" and view._job is not None and view._caller
                        and "called from" in mon.text(), message=mon.text())
        lines = [line.rstrip() for line in mon.text().splitlines()]
        whole = f"line {view._line} of {len(view._job.lines) - 1}"
        assert not any(line.endswith(" line") for line in lines), mon.text()  # "line" / "3 of 13"
        assert any(line.endswith(f"JOB {view._name}  called from {view._caller}") for line in lines)
        assert any(line.endswith(whole) for line in lines), mon.text()  # the phrase whole, below


# ---------------------------------------------------------------- 4. the I/O header
async def test_the_io_header_says_bytes_in_the_areas_range(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        await mon.show("io")
        io = mon.app.panel("io")
        await mon.until(lambda: f"bytes 1-{io.page} in 1-512" in mon.text(), message=mon.text())
        await mon.jump("io", "7950")  # the widest numbers (auxiliary relay): all of it at 80 columns
        first = 7001 + (7950 - 7001) // io.page * io.page
        await mon.until(lambda: f"bytes {first}-{first + io.page - 1} in 7001-7999" in mon.text(),
                        message=mon.text())
        assert " of 1-512" not in mon.text() and " of 7001-7999" not in mon.text()
