"""The command palette offers the app's commands; the audit trail is JSON lines and never crashes."""

from __future__ import annotations

import json
import os

import pytest

from hses_tui.tui.audit import AuditTrail
from hses_tui.tui.clock import FixedClock
from tui_helpers import Monitor, monitor


def palette_highlights(mon: Monitor, title: str) -> bool:
    """The command palette's highlighted command is ``title`` ("Go to System" for "Go to System
    (6)"): what Enter runs. The typed words
    are on screen before the palette has searched them (its results come in batches, from a
    worker): Enter then ran the command highlighted for the words before, or none (under load,
    the fleet's arming test: 2026-12-15)."""
    from textual.command import CommandList, CommandPalette

    screen = mon.app.screen
    if not isinstance(screen, CommandPalette):
        return False
    commands = screen.query_one(CommandList)
    if commands.highlighted is None:
        return False
    hit = getattr(commands.get_option_at_index(commands.highlighted), "hit", None)
    return hit is not None and str(hit.text).startswith(title)


async def run_command(mon: Monitor, title: str) -> None:
    """Ctrl+P, the command's words, Enter once the palette highlights that command."""
    await mon.press("ctrl+p")
    await mon.type(title)
    await mon.until(lambda: palette_highlights(mon, title), message=f"the palette never offered {title}")
    await mon.press("enter")


async def test_palette_goes_to_a_screen_and_sets_the_interval(tmp_path):
    async with monitor(tmp_path) as mon:
        await run_command(mon, "Go to System")
        await mon.until(lambda: mon.app.active_id == "system")
        await run_command(mon, "Set poll interval")  # then a list, in value order (issue 11 item 7)
        await mon.until(lambda: type(mon.app.screen).__name__ == "Choice")
        choice = mon.app.screen
        await mon.until(lambda: choice.query_one("#choices").option_count == len(choice.choices))  # listed
        assert [value for _, value in choice.choices] == sorted(value for _, value in choice.choices)
        choice.query_one("#choices").highlighted = [v for _, v in choice.choices].index(2.0)
        await mon.press("enter")
        await mon.until(lambda: mon.app.poller.interval == 2.0)
        assert any(n.startswith("Polling every 2 s") for n in mon.notes())
        await mon.until(lambda: "every 2s" in mon.text().splitlines()[0])


async def test_palette_download_of_the_selected_file(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("files")
        await mon.until(lambda: mon.app.panel("files").names)
        first = mon.app.panel("files").names[0]
        await run_command(mon, "Download the selected file")
        target = tmp_path / "downloads" / first
        await mon.until(lambda: target.exists())
        assert target.read_bytes() == mon.sim.state.files.get(first)


def test_audit_trail_appends_json_lines(tmp_path):
    trail = AuditTrail(tmp_path / "log", "cell3", FixedClock())
    trail.record("B005", 3, 7, "ok (read back)")
    trail.record("servo power", "OFF", "ON", "refused: command remote not set (status 0x1F, added status 0x2100)")
    lines = [json.loads(line) for line in (tmp_path / "log" / "audit.jsonl").read_text().splitlines()]
    assert lines[0] == {"time": "2026-01-01T08:00:00+00:00", "controller": "cell3", "target": "B005",
                        "old": 3, "new": 7, "result": "ok (read back)"}
    assert lines[1]["target"] == "servo power" and lines[1]["result"].startswith("refused")
    assert trail.problem == ""


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write into a read-only folder")
def test_audit_trail_in_an_unwritable_folder_says_so(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        trail = AuditTrail(folder, "cell3", FixedClock())
        trail.record("B005", 3, 7, "ok")
        assert "cannot be written" in trail.problem
    finally:
        folder.chmod(0o700)


def test_audit_trail_where_a_file_blocks_the_folder(tmp_path):
    blocker = tmp_path / "log"
    blocker.write_text("not a folder")
    trail = AuditTrail(blocker, "cell3", FixedClock())
    entry = trail.record("B005", 3, 7, "ok")
    assert entry.target == "B005" and "cannot be written" in trail.problem
