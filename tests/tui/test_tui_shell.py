"""The shell's coalescing (tui/updates.py, tui/messages.py): the newest result wins, but a
screen's "nothing new" (a read that returns None) never wipes a result not yet shown."""

from __future__ import annotations

from textual.widgets import DataTable
from tui_helpers import monitor

from hses_tui.session import ALARM_HISTORY
from hses_tui.tui.messages import ScreenData


def three_in_history(sim) -> None:
    st = sim.state
    st.history = {k: [] for k in st.history}
    st.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=8, time="2026/01/02 10:00", category=1000,
                   history=True)
    st.raise_alarm(20, "CPU COMMUNICATION ERROR", time="2026/01/03 09:00", category=0)
    st.raise_alarm(8001, "=WIRE STICK", time="2026/01/01 08:00", category=2000)
    st.clear_alarms()


async def test_nothing_new_after_a_result_does_not_wipe_it(tmp_path) -> None:
    # The Alarms screen reads its history once and then says "nothing new" (None) every round:
    # two rounds between two repaints (a loaded machine, a fast poll) lost the history for good
    # (the full TUI run showed an empty history for 15 s). Here both arrive before one paint.
    async with monitor(tmp_path, prepare=three_in_history) as mon:
        app = mon.app
        panel = await app.ready_panel("alarms")  # built, not shown: the session does not read it
        history = await panel.read(app.client)  # the screen's own read, from the simulator
        assert history is not None and len(history.history) == 3
        app.post_message(ScreenData("alarms", history, ALARM_HISTORY))
        app.post_message(ScreenData("alarms", None, ALARM_HISTORY))  # the next round: nothing new
        table = panel.query_one("#history", DataTable)
        await mon.until(lambda: table.row_count == 3, message="the history read was wiped by 'nothing new'")
        await mon.show("alarms")
        await mon.until(lambda: "CPU COMMUNICATION ERROR" in mon.text() and "=WIRE STICK" in mon.text())
