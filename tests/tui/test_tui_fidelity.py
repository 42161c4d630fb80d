"""Issue 9 item 3 in the app: the I/O table follows the controller's model (PROTOCOL.md §8), the
odd last bytes of an area are read through the client's one path, refused file operations say why."""

from __future__ import annotations

from textual.widgets import Input

from hses_tui.sim import SimConfig

from tui_helpers import monitor


async def test_fs100_io_screen_uses_the_fs100_table_and_its_remote_select_number(tmp_path):
    def prepare(sim):
        sim.state.set_variable("IO", 8201, 0b0010_0000)  # #82015 CMD REMOTE SEL on an FS100
        sim.state.set_variable("IO", 2628, 0x5A)  # the last network input of an FS100

    async with monitor(tmp_path, SimConfig(motion=False, model="fs100"), prepare=prepare) as mon:
        await mon.show("io")
        jump = mon.app.panel("io").query_one("#io-jump", Input)
        await mon.until(lambda: jump.placeholder == "jump: #82015 / 2501")
        await mon.jump("io", "#82015")
        io = mon.app.panel("io")  # a page is as tall as the table (named_pages.py)
        await mon.until(lambda: "#82010-17" in mon.text()
                        and f"bytes 8201-{min(8200 + io.page, 8220)} in 8201-8220" in mon.text())
        line = next(l for l in mon.text().splitlines() if "#82010-17" in l)
        assert "20" in line and line.count("●1") == 1
        await mon.jump("io", "2628")
        # The range label and the page's rows are painted apart: wait for the row itself.
        await mon.until(lambda: f"bytes {2501 + 127 // io.page * io.page}-2628 in 2501-2628" in mon.text()
                        and "#26280-87" in mon.text())
        assert "network input, writable" in mon.text()
        line = next(l for l in mon.text().splitlines() if "#26280-87" in l)
        assert "5A" in line


async def test_yrc1000_io_example_names_its_own_remote_select_number(tmp_path):
    async with monitor(tmp_path) as mon:
        await mon.show("io")
        jump = mon.app.panel("io").query_one("#io-jump", Input)
        await mon.until(lambda: jump.placeholder == "jump: #87015 / 2701")


async def test_dx200_io_table_is_shown_as_assumed(tmp_path):
    async with monitor(tmp_path, SimConfig(motion=False, model="dx200")) as mon:
        await mon.show("io")
        io = mon.app.panel("io")
        await mon.until(lambda: f"bytes 1-{io.page} in 1-512" in mon.text() and "read only, table assumed" in mon.text())


async def test_deleting_a_file_in_play_says_the_controller_is_in_play(tmp_path):
    from test_tui_files import select_file, type_word

    def prepare(sim):
        sim.state.set_mode("PLAY", remote=True)

    async with monitor(tmp_path, allow_writes=True, prepare=prepare) as mon:
        name = "PICK-01.JBI"
        await select_file(mon, name)
        await mon.press("x")
        await type_word(mon, name)
        await mon.until(lambda: any("PLAY mode" in note and "TEACH" in note for note in mon.notes()))
        assert name in mon.sim.state.files


async def test_a_write_answered_with_an_unknown_status_is_outcome_unknown_never_no_answer(tmp_path):
    from textual.notifications import Notify

    from test_tui_writes import confirm, open_editor, replace_text, writes_sent

    async with monitor(tmp_path, allow_writes=True) as mon:
        simulator = mon.sim.sim
        answer = simulator.handle_robot

        def unknown_status_for_writes(datagram, addr=("127.0.0.1", 0)):
            answers = answer(datagram, addr)  # the controller executes the write ...
            if datagram[24:26] == b"\x7a\x00" and datagram[29] == 0x10:
                # ... and answers with a status byte §3.1 does not define
                return [a[:25] + b"\x42" + a[26:] for a in answers]
            return answers

        simulator.handle_robot = unknown_status_for_writes
        new = (mon.sim.state.b[5] + 9) % 256
        await open_editor(mon, "B005")
        await replace_text(mon, "#value", str(new))
        await mon.press("enter")
        await confirm(mon)
        toasts = lambda: [m.notification for m in mon.messages if isinstance(m, Notify)]  # noqa: E731
        await mon.until(lambda: any(t.title == "Outcome unknown" for t in toasts()))
        [toast] = [t for t in toasts() if t.title == "Outcome unknown"]
        assert "unknown status 0x42" in toast.message and "no answer" not in toast.message
        assert writes_sent(mon) == [("B005", new)]  # applied, once


async def test_a_write_whose_read_back_fails_says_written_and_to_check(tmp_path):
    from textual.notifications import Notify

    from test_tui_writes import confirm, open_editor, replace_text, writes_sent

    async with monitor(tmp_path, allow_writes=True, timeout=0.2, retries=0) as mon:
        simulator = mon.sim.sim
        answer = simulator.handle_robot
        written = []

        def silent_after_the_write(datagram, addr=("127.0.0.1", 0)):
            answers = answer(datagram, addr)
            if datagram[24:26] == b"\x7a\x00" and datagram[29] == 0x10:
                written.append(True)
                return answers  # the write is answered ...
            return [] if written else answers  # ... and then the link goes

        simulator.handle_robot = silent_after_the_write
        new = (mon.sim.state.b[5] + 9) % 256
        await open_editor(mon, "B005")
        await replace_text(mon, "#value", str(new))
        await mon.press("enter")
        await confirm(mon)
        notes = lambda: [str(m.notification.message) for m in mon.messages if isinstance(m, Notify)]  # noqa: E731
        await mon.until(lambda: any("read-back failed" in n for n in notes()))
        [note] = [n for n in notes() if "read-back failed" in n]
        assert "B005 written (the controller answered), read-back failed: check before writing again" in note
        assert writes_sent(mon) == [("B005", new)]
