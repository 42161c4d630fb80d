"""The operator's file work, one at a time in the order it came (tui/context.py ``operators``):
with a list on the file port and more of the operator's work waiting behind it, Esc ends the
list, what waits never starts, and the Log names each exactly (it named the newest, which was not
what was cancelled: the list was, and the download waiting behind it then ran).

Real app under pilot on the real simulator (loopback UDP); every wait is a condition."""

from __future__ import annotations

from textual.widgets import DataTable

from hses_tui.sim import Faults, SimConfig
from hses_tui.sim.files import LIST
from reliability.controller import big_job
from tui_helpers import monitor


def _many_jobs(sim) -> None:
    for n in range(400):  # a list of 5 kB: 320 blocks of 16 bytes
        sim.state.files.put(f"JOB{n:04}.JBI", big_job(100))


def _listing(sim) -> bool:
    """The simulator is sending a file list right now."""
    return any(getattr(s, "service", None) == LIST for s in sim.sim.files.sessions.values())


def _log(mon) -> list[str]:
    return [e.text for e in mon.app.session.events]


async def _second_list_under_way(mon, faults: Faults) -> None:
    """The Files screen's first list read to its end, then ``r``: the list again, on the port,
    slowly (50 ms a request: 16 s or more; Esc ends it)."""
    await mon.show("files")
    panel = mon.app.panel("files")
    await mon.until(lambda: "JOB0001.JBI" in panel.names, timeout=90, message="the first list never came")
    await mon.until(lambda: not mon.app.context.operator_work)  # its preview of the first row too
    faults.service_ms = 50.0
    mon.app.list_files(panel.pattern)  # what `r` does
    await mon.until(lambda: mon.app.context.operator_work == "file list *.JBI" and _listing(mon.sim),
                    message="the second list never went out")


async def test_esc_with_a_download_waiting_behind_a_list_ends_both_and_names_each(tmp_path):
    faults = Faults()
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), faults,
                       prepare=_many_jobs) as mon:
        await _second_list_under_way(mon, faults)
        panel = mon.app.panel("files")
        table = panel.query_one("#file-table", DataTable)
        table.focus()
        table.move_cursor(row=panel.names.index("JOB0001.JBI"))
        await mon.until(lambda: panel.selected() == "JOB0001.JBI")
        await mon.press("d")  # waits behind the list: the operator's work goes in its order
        await mon.until(lambda: mon.app.session.slots.held("file") == "download JOB0001.JBI"
                        and "download JOB0001.JBI" in mon.text())
        assert mon.app.context.operator_work == "file list *.JBI" and _listing(mon.sim)  # still on the port
        await mon.press("escape")
        await mon.until(lambda: not mon.app.session.slots.held("file"), message=str(_log(mon)))
        await mon.until(lambda: not mon.app.context.operator_work)
        log = [line for line in _log(mon) if "cancelled by the operator" in line]
        assert log == [
            "file list *.JBI: cancelled by the operator",
            "download JOB0001.JBI: cancelled by the operator before it started"], log
        assert ("save", "JOB0001.JBI") not in mon.sim.counters.files  # never sent for
        assert list((tmp_path / "downloads").iterdir()) == []
        assert "download JOB0001.JBI: cancelled; nothing was saved" in mon.text()


async def test_esc_with_a_preview_waiting_behind_a_list_names_the_list(tmp_path):
    """A preview that started in the moment before the list's first block (the screen refuses one
    once a transfer runs) waits behind it, both marked as under way: Esc ends the list and the
    preview, and says so of each; the preview's file is never asked for."""
    faults = Faults()
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), faults,
                       prepare=_many_jobs) as mon:
        await _second_list_under_way(mon, faults)
        context, client = mon.app.context, mon.app.client
        ended: list[str] = []

        async def preview() -> None:  # the Files screen's _preview, past its check
            try:
                async with context.operators("preview JOB0002.JBI", passing=True):
                    await client.read_file("JOB0002.JBI")
                ended.append("read")
            except Exception as error:
                ended.append(type(error).__name__)

        mon.app.run_worker(preview(), exit_on_error=False)
        await mon.until(lambda: len(context._operator_work) == 2)
        assert context.operator_work == "file list *.JBI" and _listing(mon.sim)
        await mon.press("escape")
        await mon.until(lambda: ended and not context.operator_work, message=str(_log(mon)))
        assert ended == ["TransferCancelled"]
        log = [line for line in _log(mon) if "cancelled by the operator" in line]
        assert log == ["file list *.JBI: cancelled by the operator",
                       "preview JOB0002.JBI: cancelled by the operator before it started"], log
        assert ("save", "JOB0002.JBI") not in mon.sim.counters.files
