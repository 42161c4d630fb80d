"""Controller text is shown literally: markup in it never changes or breaks the screen."""

from __future__ import annotations

from tui_helpers import monitor


async def test_markup_in_alarm_job_string_and_file_names_is_literal(tmp_path):
    def prepare(sim):
        st = sim.state
        st.raise_alarm(1234, "[bold]HOT[/bold] [/oops]", data=1, history=False)
        st.job.job = b"[red]JOB"
        st.set_variable("S", 3, "[b]X[/b] [link=x]")
        st.files.put("[bold].JBI", b"/JOB\r\nNOP\r\nEND\r\n")

    async with monitor(tmp_path, prepare=prepare) as mon:
        await mon.until(lambda: "[red]JOB" in mon.text())
        await mon.show("alarms")
        await mon.until(lambda: "[bold]HOT[/bold] [/oops]" in mon.text())
        await mon.jump("variables", "S003")
        await mon.until(lambda: "[b]X[/b] [link=x]" in mon.text())
        await mon.show("files")
        await mon.until(lambda: "[bold].JBI" in mon.text())
        await mon.show("log")
        await mon.until(lambda: "raised 1234 [bold]HOT[/bold] [/oops]" in mon.text())
