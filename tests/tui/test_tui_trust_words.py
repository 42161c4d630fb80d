"""What the app says about the operator's file work is true (trust2): a transfer cancelled by
Esc is said as cancelled, with what was kept, never as "transfer failed"; the file slot is given
back whatever happens before the download starts."""

from __future__ import annotations

from hses_tui.sim import Faults, SimConfig
from hses_tui.tui.screens.dialogs import Confirm
from hses_tui.tui.screens.picker import FilePicker
from reliability.controller import big_job
from tui_helpers import monitor


async def test_an_esc_cancelled_upload_toast_says_cancelled_and_what_was_kept(tmp_path):
    """The toast under the title "Cancelled" read "upload BIG.JBI: transfer failed: upload
    BIG.JBI: cancelled by the operator ...": the Files line said cancelled, the toast failed."""
    local = tmp_path / "downloads" / "BIG.JBI"
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=16), Faults(service_ms=5.0),
                       prepare=lambda sim: sim.state.set_mode("TEACH", remote=True),  # a YRC1000 loads in TEACH
                       allow_writes=True) as mon:
        local.write_bytes(big_job(2_000_000))  # thousands of blocks: seconds to cancel in
        client = mon.app.client
        await mon.show("files")
        await mon.until(lambda: mon.app.panel("files").names)
        await mon.press("u")
        await mon.until(lambda: isinstance(mon.app.screen, FilePicker))
        await mon.type(local.name)
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: client.transferring)
        await mon.press("escape")
        await mon.until(lambda: any(n.startswith("upload BIG.JBI") for n in mon.notes()), message=str(mon.notes()))
        toast = next(n for n in mon.notes() if n.startswith("upload BIG.JBI"))
        assert "failed" not in toast, toast
        assert toast.startswith("upload BIG.JBI: cancelled by the operator"), toast
        assert "the controller did not store the file" in toast, toast
        assert toast.count("BIG.JBI") == 1, toast  # not "upload BIG.JBI: ... upload BIG.JBI: ..."
        assert mon.sim.state.files.get("BIG.JBI") is None


async def test_a_download_whose_files_screen_is_not_there_gives_the_file_slot_back(tmp_path):
    """``_download`` asked for the Files screen before its ``try``: when that raised (the screen
    not built, or gone as the screens are replaced), the "file" slot was never given back and
    every later transfer said one was under way."""
    async with monitor(tmp_path) as mon:
        slots = mon.app.session.slots
        assert mon.app.built("files") is None  # never shown: not built (panes.py)
        mon.app.download_file("MASTER.JBI")
        await mon.until(lambda: not slots.held("file"), timeout=10, message=f"the file slot: {slots.held('file')!r}")
        assert not (tmp_path / "downloads" / "MASTER.JBI").exists()
        assert "Traceback" not in mon.text()
