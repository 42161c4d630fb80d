"""The controller's own words on screen (issue 11 items 2, 4, 7): the names it serves beside the
addresses, the executing job in context, the Files preview and filter, the P editor's frames,
lists instead of typed names, and what the keys say they did. All against the simulator."""

from __future__ import annotations

from textual.widgets import Input, Select

from hses_tui.protocol import Frame
from hses_tui.tui.screens.choice import Choice
from hses_tui.tui.screens.dialogs import Confirm
from hses_tui.tui.screens.editor import VariableEditor
from hses_tui.tui.screens.picker import FilePicker
from tui_helpers import Monitor, monitor


def squeezed(mon: Monitor) -> str:
    """The screen's words, one space apart (line numbers are right-aligned)."""
    return " ".join(mon.text().split())


def _names_loaded(mon: Monitor) -> bool:
    report = mon.app.context.report
    return report is not None and report.fresh


async def test_variables_and_io_show_the_names_the_controller_serves_and_jump_by_name(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.until(lambda: _names_loaded(mon), message="the name files were never loaded")
        await mon.show("variables")
        await mon.until(lambda: "B000     CYCLE_MODE" in mon.text(), message="no name beside B000")
        await mon.jump("variables", "part_count")  # a name, any case
        panel = mon.app.panel("variables")
        await mon.until(lambda: str(panel.selected()) == "B010", message="the name did not jump to B010")
        assert "B010     PART_COUNT" in mon.text()
        await mon.jump("variables", "WIRE")  # part of a name: the first that has it
        await mon.until(lambda: str(panel.selected()) == "R002", message="no jump to WIRE_SPEED")
        await mon.jump("io", "door closed")
        await mon.until(lambda: "#00012 DOOR CLOSED:" in mon.text(), message="no signal name on the I/O screen")
        assert mon.app.panel("io").selected_signal() == (1, 2)
        assert "0 WORK PRESENT" in mon.text()  # the byte's names beside its bits


async def test_the_editor_and_the_confirmation_name_the_variable(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.until(lambda: _names_loaded(mon))
        await mon.jump("variables", "B010")
        panel = mon.app.panel("variables")
        await mon.until(lambda: str(panel.selected()) == "B010" and 10 in panel.values)
        old = panel.values[10]
        new = (old + 1) % 256
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor))
        assert "Edit B010 PART_COUNT" in mon.text()
        field = mon.app.screen.query_one("#value", Input)
        field.value = str(new)
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert f"B010 PART_COUNT:  {old}  ->  {new}" in mon.text()
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.b[10] == new)


async def test_the_job_listing_follows_the_running_job_line(tmp_path):
    async with monitor(tmp_path, size=(160, 50)) as mon:  # the listing beside the axes (120+ columns)
        state = mon.sim.state
        state.job.line = 3
        await mon.until(lambda: "> 3 CALL JOB:WELD-A02" in squeezed(mon), message="line 3 not marked")
        assert "L3 CALL JOB:WELD-A02" in mon.text().splitlines()[1]  # the status line at 80 columns too
        state.job.line = 5
        await mon.until(lambda: "> 5 CALL JOB:WELD-A04" in squeezed(mon), message="the listing did not follow")
        # The called job: its own listing, downloaded when it starts, and who called it.
        state.tasks[1].job, state.tasks[1].line = b"PICK-01", 3  # a sub task (0x73 instance 2)
        state.job.job, state.job.line = b"WELD-A02", 2
        called = mon.sim.state.files.get("WELD-A02.JBI").decode().split("\r\n")
        second = called[called.index("NOP") + 2]
        await mon.until(lambda: f"> 2 {second}" in squeezed(mon), message="the called job's listing not shown")
        assert "JOB WELD-A02 called from MASTER" in squeezed(mon)
        await mon.until(lambda: "sub 1 PICK-01 L3" in squeezed(mon), message="the sub task's job not shown")


async def test_the_job_listing_at_80_columns_keeps_the_instruction_in_the_status_line(tmp_path):
    async with monitor(tmp_path, size=(80, 24)) as mon:
        mon.sim.state.job.line = 2
        await mon.until(lambda: "L2 CALL JOB:WELD-A01" in mon.text().splitlines()[1])
        await mon.show("variables")  # the job is not read here: no old line shown as current
        await mon.until(lambda: "L2 CALL" not in mon.text().splitlines()[1], timeout=20)


async def test_files_filter_matches_substrings_and_the_preview_compares_the_local_copy(tmp_path):
    async with monitor(tmp_path) as mon:
        job = mon.sim.state.files.get("WELD-A01.JBI")
        older = job.replace(b"///DATE 2024/05/14 08:30", b"///DATE 2023/01/02 07:00")
        assert older != job
        (tmp_path / "downloads" / "WELD-A01.JBI").write_bytes(older)
        await mon.show("files")
        panel = mon.app.panel("files")
        await mon.until(lambda: panel.names)
        field = panel.query_one("#pattern", Input)
        field.focus()
        await mon.press("home", "ctrl+k")
        await mon.type("weld")
        await mon.press("enter")
        await mon.until(lambda: panel.names and all("WELD" in n for n in panel.names), message="no substring match")
        assert panel.names[0] == "WELD-A01.JBI" and "5 of 10 *.JBI file(s) match weld" in mon.text()
        await mon.until(lambda: "local copy: older" in mon.text(), message="no comparison with the local copy")
        assert "1 MOVJ C00000" in squeezed(mon)  # the instructions, numbered from NOP = 0
        field.focus()
        await mon.press("home", "ctrl+k")
        await mon.type("NOSUCHJOB")
        await mon.press("enter")
        await mon.until(lambda: "nothing matches NOSUCHJOB" in mon.text())
        assert panel.names == []


async def test_p_editor_frame_switch_converts_nothing_and_checks_angles(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.jump("variables", "P001")
        panel = mon.app.panel("variables")
        await mon.until(lambda: str(panel.selected()) == "P001" and 1 in panel.values)
        before = mon.sim.state.p[1]
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor))
        editor = mon.app.screen
        assert editor.old.frame == Frame.ROBOT
        # What the screen shows, once it is laid out (a new screen, a longer problem line): waited on.
        await mon.until(lambda: "Rx deg" in mon.text() and "X mm" in mon.text())
        shown = [editor.query_one(f"#axis{a}", Input).value for a in range(6)]
        editor.query_one("#frame", Select).value = Frame.PULSE
        await mon.until(lambda: all(editor.query_one(f"#axis{a}", Input).value == "" for a in range(8)))
        await mon.until(lambda: "nothing is converted" in mon.text())
        editor.submit()
        await mon.until(lambda: "S is empty" in mon.text())
        assert isinstance(mon.app.screen, VariableEditor)
        editor.query_one("#frame", Select).value = Frame.ROBOT
        await mon.until(lambda: [editor.query_one(f"#axis{a}", Input).value for a in range(6)] == shown)
        editor.query_one("#axis3", Input).value = "200"
        editor.submit()
        await mon.until(lambda: "outside -180..180" in mon.text())
        await mon.press("escape")
        assert mon.sim.state.p[1] == before and mon.sim.counters.writes == []


async def test_select_job_from_the_controller_list_and_cycle_from_a_list(tmp_path):
    def remote_play(sim) -> None:  # where the controller takes a job select over HSES
        sim.state.set_mode("PLAY", remote=True)

    async with monitor(tmp_path, allow_control=True, prepare=remote_play) as mon:
        await mon.show("dashboard")
        await mon.press("j")
        await mon.until(lambda: isinstance(mon.app.screen, Choice))
        choice = mon.app.screen
        labels = [label for label, _ in choice.choices]
        assert "WELD-A01" in labels and not any(label.upper().endswith(".JBI") for label in labels)
        await mon.until(lambda: choice.query_one("#choices").option_count == len(choice.choices))
        field = choice.query_one("#choice-filter", Input)
        field.focus()
        await mon.type("a03")
        await mon.until(lambda: [c[1] for c in choice.shown] == ["WELD-A03"])
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert "Select job WELD-A03" in squeezed(mon) and "will refuse" not in mon.text()
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.job.job == b"WELD-A03")


async def test_bad_jump_is_cleared_and_keys_say_what_they_did(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.jump("variables", "Q77")
        field = mon.app.panel("variables").query_one("#jump", Input)
        await mon.until(lambda: any("Q77" in n for n in mon.notes()))
        assert field.value == "" and not field.has_focus
        await mon.jump("io", "nonsense")
        io_field = mon.app.panel("io").query_one("#io-jump", Input)
        await mon.until(lambda: any("'nonsense' is no I/O signal" in n for n in mon.notes()))
        assert io_field.value == "" and not io_field.has_focus
        await mon.press("plus")
        await mon.until(lambda: any("Polling every 0.2 s (was 0.25 s)" in n for n in mon.notes()))
        await mon.press("space")
        await mon.until(lambda: any(n.startswith("Polling paused") for n in mon.notes()))
        await mon.press("space")
        await mon.until(lambda: any(n == "Polling resumed." for n in mon.notes()))


async def test_the_upload_picker_reaches_any_folder_typed_in(tmp_path):
    elsewhere = tmp_path / "elsewhere" / "jobs"
    elsewhere.mkdir(parents=True)
    (elsewhere / "FAR.JBI").write_bytes(b"/JOB\r\n//NAME FAR\r\n//INST\r\nNOP\r\nEND\r\n")
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.show("files")
        await mon.until(lambda: mon.app.panel("files").names)
        await mon.press("u")
        await mon.until(lambda: isinstance(mon.app.screen, FilePicker))
        picker = mon.app.screen
        field = picker.query_one("#path", Input)
        field.focus()
        await mon.type(str(elsewhere))  # a folder outside the download folder: the tree goes there
        await mon.press("enter")
        await mon.until(lambda: picker.query_one("#tree").path == elsewhere)
        assert field.value == "" and isinstance(mon.app.screen, FilePicker)
        await mon.type("FAR.JBI")  # now relative to that folder
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        assert "FAR.JBI" in mon.text()
        await mon.press("escape")
        assert mon.sim.counters.files == [] or all(f[0] == "save" for f in mon.sim.counters.files)


async def test_the_palette_screenshot_makes_its_folder(tmp_path, monkeypatch):
    home = tmp_path / "home"
    monkeypatch.setenv("HOME", str(home))  # no ~/Downloads yet
    monkeypatch.setenv("XDG_CONFIG_HOME", str(home / ".config"))
    async with monitor(tmp_path) as mon:
        assert not (home / "Downloads").exists()
        mon.app.deliver_screenshot()  # what the palette's "Screenshot" calls
        await mon.until(lambda: list((home / "Downloads").glob("*.svg")), message="no screenshot saved")
        assert "hses-tui" in next((home / "Downloads").glob("*.svg")).read_text()


async def test_the_audit_writes_positions_in_engineering_units_beside_raw(tmp_path):
    import json

    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.jump("variables", "P001")
        panel = mon.app.panel("variables")
        await mon.until(lambda: str(panel.selected()) == "P001" and 1 in panel.values)
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor))
        mon.app.screen.query_one("#axis0", Input).value = "812.5"  # X in mm
        mon.app.screen.submit()
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.p[1][5] == 812500)  # µm on the wire (PROTOCOL.md §4.2)
        await mon.until(lambda: mon.app.audit.path.exists() and mon.app.audit.path.read_text().strip())
        [line] = [json.loads(x) for x in mon.app.audit.path.read_text().splitlines()]
        assert line["target"] == "P001" and line["new"]["frame"] == "ROBOT"
        assert line["new"]["values"][0] == "812.500 mm" and line["new"]["raw"][0] == 812500
        assert line["new"]["values"][3].endswith(" deg") and isinstance(line["old"]["raw"][3], int)


async def test_the_operators_file_list_goes_before_the_name_files(tmp_path):
    from hses_tui.sim import Faults, SimConfig

    # 64-byte blocks, 5 ms a request: each name file takes a second or more to read.
    async with monitor(tmp_path, SimConfig(motion=False, file_block_size=64), Faults(service_ms=5.0)) as mon:
        def reading(name: str) -> bool:
            return any(getattr(s, "name", "") == name for s in mon.sim.sim.files.sessions.values())

        panel = await mon.app.ready_panel("files")  # built, not shown (a screen is built when first needed)
        saved_when_listed: list = []
        show_names = panel.show_names

        def listed(names, pattern):  # what the controller had sent in full when the list arrived
            saved_when_listed.append(list(mon.sim.counters.files))
            show_names(names, pattern)

        panel.show_names = listed
        # Whichever name file is under way (under load the first may be done before we look).
        files = ("IONAME.DAT", "EXIONAME.DAT", "VARNAME.DAT")
        busy = await mon.until(lambda: next((f for f in files if reading(f)), None),
                               message="no name file was ever being read")
        await mon.show("files")
        await mon.until(lambda: panel.names, timeout=30, message="no file list")
        # The list did not wait for the name file under way: that one was stopped, and is read later.
        assert ("save", busy) not in saved_when_listed[0]
        await mon.until(lambda: ("save", busy) in mon.sim.counters.files, timeout=60,
                        message=f"{busy} was not read again after the list")


async def _filter(mon: Monitor, screen_id: str, text: str) -> None:
    """/ on a paged screen, then type part of a name (the list follows each key)."""
    await mon.show(screen_id)
    await mon.press("slash")
    await mon.type(text)


async def test_variables_filter_by_name_lists_only_the_named_ones_with_live_values(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.until(lambda: _names_loaded(mon), message="the name files were never loaded")
        state = mon.sim.state
        state.b[10], state.d[0] = 42, 123456
        panel = await mon.app.ready_panel("variables")
        await mon.show("variables")
        await mon.press("question_mark")  # the help names the key
        await mon.until(lambda: "/ Filter by name" in squeezed(mon), message="the help does not name /")
        await mon.press("escape")
        await _filter(mon, "variables", "part")  # PART_COUNT (B010) and PARTS_MADE (D000)
        await mon.until(lambda: [str(a) for a in panel.filtered] == ["B010", "D000"],
                        message="the filter did not list B010 and D000")
        await mon.until(lambda: "B010 PART_COUNT 42 D000 PARTS_MADE 123456" in squeezed(mon),
                        message="no values beside the names")
        assert "B000" not in mon.text() and "B011" not in mon.text()  # only what matches
        state.b[10] = 43  # read as usual: the new value comes
        await mon.until(lambda: "B010 PART_COUNT 43" in squeezed(mon), message="the filtered values are not live")
        await mon.press("ctrl+u")  # emptied: the pages again
        await mon.until(lambda: 0 in panel.values and "B000     CYCLE_MODE" in mon.text())
        await mon.type("nosuchname")
        await mon.until(lambda: "no name has 'nosuchname'" in mon.text(), message="no word for nothing found")
        assert panel.filtered == {} and "PART_COUNT" not in mon.text()
        await mon.press("escape")  # back to the pages of B
        await mon.until(lambda: "B000     CYCLE_MODE" in mon.text() and not panel.filter)
        assert panel.query_one("#jump", Input).display and not panel.query_one("#var-filter", Input).display


async def test_io_filter_by_name_lists_the_bytes_of_any_area_with_the_name(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.until(lambda: _names_loaded(mon), message="the name files were never loaded")
        panel = await mon.app.ready_panel("io")
        output = next(a for a in panel.areas if a.name == "general output").first
        mon.sim.state.io[output] = 0x01  # CLAMP (the first output) on
        await _filter(mon, "io", "clamp")  # CLAMP CLOSED (#00011) and CLAMP (the first output)
        await mon.until(lambda: list(panel.values) == [1, output], message="the filter did not list bytes 1 and the output")
        await mon.until(lambda: panel.values[output] == 0x01, message="the output byte is not read")
        shown = mon.text()
        assert "0 WORK PRESENT · 1 CLAMP" in shown and "0 CLAMP · 1 TORCH" in shown and "#00010-17" in shown
        assert f"#{output * 10:05d}" in shown and "#00020-27" not in shown
        await mon.press("enter")  # to the table, the filter stays
        await mon.until(lambda: mon.app.focused is panel.query_one("#io-table"))
        await mon.press("down", "right", "right", "right")  # bit 0 of the output byte
        await mon.until(lambda: f"#{output * 10:05d} CLAMP: ON" in mon.text(), message="no signal line for the found byte")
        await mon.press("slash", "ctrl+u")
        await mon.type("no such signal")
        await mon.until(lambda: "no name has 'no such signal'" in mon.text())
        assert panel.values == {}
        await mon.press("escape")
        await mon.until(lambda: not panel.filter and list(panel.values)[:1] == [panel.area.first])


async def test_the_names_are_read_again_every_few_minutes_and_a_changed_file_is_shown(tmp_path):
    from hses_tui.tui.clock import FixedClock

    clock = FixedClock()  # the refresh is due when this clock says so: no waiting on real minutes
    async with monitor(tmp_path, clock=clock, names_refresh=120.0) as mon:
        def reads() -> int:
            return mon.sim.counters.files.count(("save", "VARNAME.DAT"))

        await mon.until(lambda: _names_loaded(mon), message="the name files were never loaded")
        await mon.show("variables")
        await mon.until(lambda: "B000 CYCLE_MODE" in squeezed(mon), message="no name beside B000")
        files = mon.sim.state.files
        files.put("VARNAME.DAT", files.get("VARNAME.DAT").replace(b"0,0,CYCLE_MODE", b"0,0,SHIFT_MODE"))
        before = reads()
        clock.advance(60)  # not due yet: a tick of the app comes and goes without a read
        ticks = mon.app.context.tick
        seen: list[int] = []
        mon.app.context.tick = lambda: (seen.append(1), ticks())  # count the app's 1 s ticks
        await mon.until(lambda: len(seen) >= 2, message="the app's tick never came")
        assert reads() == before and "B000 CYCLE_MODE" in squeezed(mon)
        slots = mon.app.session.slots
        assert slots.take("file", "download MASTER.JBI")  # the operator's file work holds the port
        clock.advance(61)  # 121 s since the last read: due, but the port is not free
        seen.clear()
        await mon.until(lambda: len(seen) >= 2, message="the app's tick never came")
        assert reads() == before and "B000 CYCLE_MODE" in squeezed(mon)
        slots.give("file")  # the port is free: the re-read goes
        await mon.until(lambda: "B000 SHIFT_MODE" in squeezed(mon), timeout=30,
                        message="the changed VARNAME.DAT was not read again or not shown")
        assert reads() == before + 1 and "CYCLE_MODE" not in mon.text()
        assert any(e.kind == "names" and "names changed (VARNAME.DAT)" in e.text for e in mon.app.events)


async def test_a_variable_found_by_the_filter_is_edited_at_its_own_address(tmp_path):
    async with monitor(tmp_path, allow_writes=True) as mon:
        await mon.until(lambda: _names_loaded(mon), message="the name files were never loaded")
        panel = await mon.app.ready_panel("variables")
        await _filter(mon, "variables", "shift")  # SHIFT_TOTAL is D001: another type, not row 1 of B
        await mon.until(lambda: [str(a) for a in panel.filtered] == ["D001"], message="D001 not found")
        await mon.press("enter")
        await mon.until(lambda: str(panel.selected()) == "D001")
        old = panel.filtered[panel.selected()]
        await mon.press("e")
        await mon.until(lambda: isinstance(mon.app.screen, VariableEditor))
        assert "Edit D001 SHIFT_TOTAL" in mon.text()
        mon.app.screen.query_one("#value", Input).value = str(old + 7)
        await mon.press("enter")
        await mon.until(lambda: isinstance(mon.app.screen, Confirm))
        await mon.click("#ok")
        await mon.until(lambda: mon.sim.state.d[1] == old + 7, message="D001 was not written")
        await mon.until(lambda: f"D001 SHIFT_TOTAL {old + 7}" in squeezed(mon))


async def test_esc_on_an_upload_waiting_behind_the_apps_own_name_file_cancels_it(tmp_path):
    """Regression: Esc while the operator's upload had its turn but the app's own name file still
    held the file port (a transfer under way, ours: ``_in_transfer``) was caught by no branch of
    ``cancel_operator_work``: nothing was said, and the upload went out once the name file ended.
    The moment is held open here: the client's file lock is held while ours waits for it (so the
    upload comes while ours has no transfer to give way), then ours stays on a silent port."""
    from hses_tui.sim import Faults

    faults = Faults()
    async with monitor(tmp_path, faults=faults, allow_writes=True, file_timeout=30.0) as mon:
        context, client = mon.app.context, mon.app.client
        # The names and the running job's listing read, nothing of ours waiting for the port.
        await mon.until(lambda: _names_loaded(mon) and context.job is not None and context.job_note == ""
                        and not context._busy(), message="names or the job listing never in")
        (tmp_path / "downloads" / "NEW.JBI").write_bytes(b"/JOB\r\n//NAME NEW\r\n//INST\r\nNOP\r\nEND\r\n")
        await client._file_lock.acquire()
        try:
            faults.file_port_silent = True  # ours, once on the port, stays there
            context.reload_names()  # what the palette's "Reload names" does
            await mon.until(lambda: context._in_transfer == "names", message="the names never asked for the port")
            mon.app.with_panel("files", lambda _: mon.app.upload_file())  # what the palette's "Upload" does
            await mon.until(lambda: isinstance(mon.app.screen, FilePicker))
            mon.app.screen.query_one("#path", Input).focus()
            await mon.type("NEW.JBI")
            await mon.press("enter")
            await mon.until(lambda: isinstance(mon.app.screen, Confirm))
            await mon.click("#ok")
            await mon.until(lambda: context.operator_work == "upload NEW.JBI", message="the upload never had its turn")
        finally:
            client._file_lock.release()
        # Ours took the port first (it was waiting for it): the upload waits behind its transfer.
        await mon.until(lambda: client.transferring and context._in_transfer == "names")
        assert context.operator_work == "upload NEW.JBI"
        await mon.press("escape")
        await mon.until(lambda: "upload NEW.JBI: cancelled by the operator before it started"
                        in [e.text for e in mon.app.session.events],
                        message=str([e.text for e in mon.app.session.events]))
        await mon.until(lambda: not context.operator_work and not context._operator_work)
        await mon.until(lambda: any("upload NEW.JBI" in n and "cancelled" in n for n in mon.notes()),
                        message=str(mon.notes()))  # said to the operator (a toast: Files is not shown)
        faults.file_port_silent = False
        assert ("load", "NEW.JBI") not in mon.sim.counters.files
        assert mon.sim.state.files.get("NEW.JBI") is None



def _sending(mon: Monitor, name: str = "") -> bool:
    """The simulator is sending a file (``name``: that one) right now."""
    from hses_tui.sim.files import SAVE

    return any(s.service == SAVE and (not name or s.name == name)
               for s in mon.sim.sim.files.sessions.values() if hasattr(s, "service"))


async def test_the_apps_own_reads_take_the_port_one_at_a_time_and_give_way_to_the_operator(tmp_path):
    """Regression: a name file and the running job's listing could both find the port free in one
    moment (here the name files wait for the client's file lock when the job changes). The job
    read then waited on the lock with ``_in_transfer`` saying "job", the name file ended and
    cleared it, the next name file set "names" while the job was read: the operator's download
    made the job read give way as if it were the name file, then waited behind the next name
    file (endless here): never sent."""
    import dataclasses

    from textual.worker import WorkerState

    async with monitor(tmp_path) as mon:
        context, client = mon.app.context, mon.app.client
        await mon.app.ready_panel("files")  # built, not shown (d is pressed there)
        await mon.until(lambda: _names_loaded(mon) and context.job is not None and context.job_note == ""
                        and not context._busy(), message="names or the job listing never in")
        await client._file_lock.acquire()
        try:
            context.reload_names()  # what the palette's "Reload names" does
            await mon.until(lambda: context._in_transfer == "names", message="the names never asked for the port")
            mon.sim.state.job.job = b"WELD-A01"  # the job read wants the port too, in the same moment
            # Its worker running: it has looked at the port (its first step does, at once).
            await mon.until(lambda: context.job_name == "WELD-A01" and any(
                w.group == "job listing" and w.state == WorkerState.RUNNING for w in mon.app.workers))
            # From now on a file sent never ends (its blocks again and again): whichever of ours
            # is on the port stays there until it gives way.
            mon.sim.sim.config = dataclasses.replace(mon.sim.sim.config, endless_download=True)
        finally:
            client._file_lock.release()
        await mon.until(lambda: client.transferring and _sending(mon), message="none of ours on the port")
        mon.app.download_file("TEST.JBI")  # what d does on the Files screen
        await mon.until(lambda: _sending(mon, "TEST.JBI"), message="the operator's download never went out")
        await mon.press("escape")
        await mon.until(lambda: "download TEST.JBI: cancelled by the operator" in [e.text for e in mon.app.session.events],
                        message=str([e.text for e in mon.app.session.events]))
        await mon.until(lambda: not context.operator_work)
        assert not (tmp_path / "downloads" / "TEST.JBI").exists()


async def test_the_called_jobs_listing_is_shown_once_downloaded_not_after_the_sub_tasks_reads(tmp_path):
    """Regression (the listing stayed "(downloading)" 15 s at load 19): after the job's download
    the sub tasks are read (0x73 instances 2-16 on a YRC1000: 15 requests on the robot port, each
    in its turn with the poll) and the listing was shown only after them. Here the first sub task
    read gets no answer (30 s timeout): the downloaded listing is shown meanwhile."""
    held = {"seen": 0}

    def hold_sub_task_reads(sim) -> None:
        inner = sim.sim
        handle = inner.handle_robot

        def holding(datagram: bytes, addr):
            # Command 0x73 (job info) at bytes 24-25, its instance at 26-27 (PROTOCOL.md §2):
            # instance 1 is the master task the dashboard reads, 2.. the sub tasks.
            if (len(datagram) >= 32 and int.from_bytes(datagram[24:26], "little") == 0x73
                    and int.from_bytes(datagram[26:28], "little") >= 2 and held.get("on")):
                held["seen"] += 1
                return []
            return handle(datagram, addr)

        inner.handle_robot = holding

    async with monitor(tmp_path, size=(160, 50), prepare=hold_sub_task_reads, timeout=30.0) as mon:
        await mon.until(lambda: mon.app.context.job_name == "MASTER" and mon.app.context.job is not None)
        held["on"] = True
        mon.sim.state.job.job, mon.sim.state.job.line = b"WELD-A02", 2
        called = mon.sim.state.files.get("WELD-A02.JBI").decode().split("\r\n")
        second = called[called.index("NOP") + 2]
        await mon.until(lambda: held["seen"] > 0, message="the sub tasks were never read")
        await mon.until(lambda: f"> 2 {second}" in squeezed(mon), message="the downloaded listing not shown")
        assert "(downloading)" not in mon.text()
