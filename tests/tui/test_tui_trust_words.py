"""What the app says about the operator's file work is true (trust2): the file slot is given back
whatever happens before the download starts. (A transfer cancelled by Esc said as cancelled, with
what was kept, never as "transfer failed": test_tui_friction's cancelled-upload test.)"""

from __future__ import annotations

from tui_helpers import monitor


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
