"""File screen workflows: download (bytes compared), overwrite with a typed confirmation,
upload from the local picker (found in the simulator), delete with a typed confirmation."""

from __future__ import annotations

from textual.widgets import DataTable, Input

from hses_tui.tui.screens.dialogs import Confirm, TypedConfirm
from hses_tui.tui.screens.picker import FilePicker
from reliability.controller import big_job
from tui_helpers import Monitor, monitor


async def select_file(mon: Monitor, name: str) -> None:
    await mon.show("files")
    panel = mon.app.panel("files")
    await mon.until(lambda: name in panel.names)
    table = panel.query_one("#file-table", DataTable)
    table.focus()
    table.move_cursor(row=panel.names.index(name))
    await mon.until(lambda: panel.selected() == name)


async def type_word(mon: Monitor, word: str) -> None:
    await mon.until(lambda: isinstance(mon.app.screen, TypedConfirm))
    await mon.type(word)
    await mon.press("enter")


async def pick_for_upload(mon: Monitor, local) -> None:
    """Files, then u, then ``local``'s name typed in the picker (relative to the download folder)."""
    await mon.show("files")
    await mon.until(lambda: mon.app.panel("files").names)
    await mon.press("u")
    await mon.until(lambda: isinstance(mon.app.screen, FilePicker))
    mon.app.screen.query_one("#path", Input).focus()
    await mon.type(local.name)
    await mon.press("enter")


async def test_download_saves_the_exact_bytes(tmp_path):
    async with monitor(tmp_path) as mon:
        name = "TEST.JBI"
        await select_file(mon, name)
        await mon.press("d")
        target = tmp_path / "downloads" / name
        await mon.until(lambda: target.exists())
        assert target.read_bytes() == mon.sim.state.files.get(name)
        await mon.until(lambda: f"downloaded {name}" in mon.text())
        assert [p.name for p in target.parent.iterdir()] == [name]  # no temporary files left


async def test_download_over_an_existing_local_file_asks_yes_or_no(tmp_path):
    # A local copy is the operator's to replace: yes / no, not a typed name (issue 11 item 7).
    async with monitor(tmp_path) as mon:
        name = "HOME.JBI"
        target = tmp_path / "downloads" / name
        target.write_bytes(b"old local copy")
        await select_file(mon, name)
        await mon.press("d")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert "exists already" in mon.text()
        # A download sends nothing either way: Cancel keeps the local copy, and the hint says so.
        hint = str(mon.app.screen.query_one("#hint").render())
        assert "Esc: the local file is kept." in hint and "nothing is sent" not in hint, hint
        await mon.press("escape")
        await mon.until(lambda: not isinstance(mon.app.screen, Confirm))
        assert target.read_bytes() == b"old local copy"
        await mon.press("d")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: target.read_bytes() == mon.sim.state.files.get(name))


async def test_upload_from_the_picker_puts_the_file_in_the_controller(tmp_path):
    job = b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\n///DATE 2024/05/14 10:00\r\n" \
          b"///ATTR SC,RW\r\n///GROUP1 RB1\r\nNOP\r\nEND\r\n"
    local = tmp_path / "downloads" / "NEWJOB.JBI"
    async with monitor(tmp_path, allow_writes=True) as mon:
        local.write_bytes(job)
        await pick_for_upload(mon, local)
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert "NEWJOB.JBI" in mon.text()
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.files.get("NEWJOB.JBI") == job)
        await mon.until(lambda: "NEWJOB.JBI" in mon.app.panel("files").names)
        assert ("load", "NEWJOB.JBI") in mon.sim.counters.files
        assert '"target": "file NEWJOB.JBI"' in mon.app.audit.path.read_text()


async def test_upload_over_an_existing_controller_file_needs_the_typed_name(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        original = mon.sim.state.files.get("TEST.JBI")
        local = tmp_path / "downloads" / "TEST.JBI"
        local.write_bytes(original.replace(b"NOP", b"NOP\r\n'changed here", 1))
        await pick_for_upload(mon, local)
        await type_word(mon, "TEST.JBI")
        await mon.until(lambda: mon.sim.state.files.get("TEST.JBI") == local.read_bytes())


async def test_delete_needs_the_typed_name(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        name = "PICK-01.JBI"
        await select_file(mon, name)
        await mon.press("x")
        await type_word(mon, name)
        await mon.until(lambda: name not in mon.sim.state.files)
        await mon.until(lambda: name not in mon.app.panel("files").names)
        assert ("delete", name) in mon.sim.counters.files


async def test_a_long_download_moves_the_bar_a_few_times_a_second_and_ends_full(tmp_path, monkeypatch):
    # The progress callback comes for every block; the bar moves at most every PROGRESS_EVERY
    # seconds and on the last block, so a transfer does not wait on the screen (issue 14). Each
    # move is checked against the clock reading the screen itself decided by (files.monotonic),
    # never against the test's wall time: the download lasts 0.1 s or 10 s as the machine allows.
    from textual.widgets import ProgressBar

    from hses_tui.protocol.framing import MAX_DATA
    from hses_tui.tui.screens import files

    clock, read = files.monotonic, [0.0]

    def reading() -> float:
        read[0] = clock()
        return read[0]

    monkeypatch.setattr(files, "monotonic", reading)
    moves: list[tuple[float, float | None, float]] = []  # (the screen's clock, total, progress)
    calls: list[float] = []  # the screen's clock at each progress callback
    update, progress, inside = ProgressBar.update, files.Files.transfer_progress, [False]

    def counted(self, **kwargs):
        # The app's own calls only: ProgressBar's watchers call update again from inside (its
        # progress watcher: update(progress=...)); counted, the CI saw 479 twice and a full bar
        # followed by (None, full), which the app never drew.
        if self.id == "transfer-bar" and "progress" in kwargs and not inside[0]:
            moves.append((read[0], kwargs.get("total"), kwargs["progress"]))
        outer, inside[0] = inside[0], True
        try:
            return update(self, **kwargs)
        finally:
            inside[0] = outer

    def called(self, done, total):
        progress(self, done, total)
        calls.append(read[0])

    monkeypatch.setattr(ProgressBar, "update", counted)
    monkeypatch.setattr(files.Files, "transfer_progress", called)
    data = big_job(200_000)  # hundreds of blocks
    async with monitor(tmp_path, prepare=lambda sim: sim.state.files.put("BIG.JBI", data)) as mon:
        await select_file(mon, "BIG.JBI")
        target = tmp_path / "downloads" / "BIG.JBI"
        moves.clear()
        await mon.press("d")
        await mon.until(lambda: target.exists(), 30)
        assert target.read_bytes() == data
        assert len(calls) == -(-len(data) // MAX_DATA)  # one callback a block
        assert moves[0][1:] == (None, 0), moves[:3]  # the bar starts empty, total unknown
        assert moves[-1][1:] == (len(data), len(data)), moves[-3:]  # the last block drawn: full
        drawn = [p for _, _, p in moves]
        assert drawn == sorted(drawn), moves  # never backwards
        between = moves[1:-1]  # the moves the throttle decided (the first and the full one are not)
        gaps = [b[0] - a[0] for a, b in zip(between, between[1:])]
        assert all(gap >= files.PROGRESS_EVERY for gap in gaps), (gaps, moves)
        # Far fewer moves than blocks, unless the blocks came further apart than the throttle.
        if calls[-1] - calls[0] < (len(calls) - 2) * files.PROGRESS_EVERY:
            assert len(moves) < len(calls), (len(moves), len(calls))
