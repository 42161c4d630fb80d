"""`h` holds the robot before the retry of a poll read that the controller left unanswered: with
the app's asyncio poller (one client, one request in flight), HOLD does not wait for that read's
retries (client/gate.py). The order is the simulator's own record of what reached it."""

from __future__ import annotations

from hses_tui.protocol import decode_request
from hses_tui.sim import Faults
from tui_helpers import monitor

HOLD = (0x83, 1)


def cell_in_play(sim) -> None:
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True


def in_flight(mon):
    """The last request that reached the simulator, if the app's client still waits for it."""
    if not mon.sim.arrivals:
        return None
    last = decode_request(mon.sim.arrivals[-1])
    waiting = {rid for port in mon.app.client._robot.ports for rid in port.in_flight}
    return last if last.request_id in waiting else None


async def test_h_while_a_poll_read_waits_for_a_lost_answer_holds_before_that_reads_retry(tmp_path):
    faults = Faults()
    async with monitor(tmp_path, faults=faults, prepare=cell_in_play, allow_control=True,
                       timeout=2.0, retries=2) as mon:
        sim = mon.sim
        faults.answer_loss = 1.0  # the controller goes quiet: the next poll read's answer is lost
        # (lost_answer counts the file port's too: wait for the robot port's read in flight)
        waiting = await mon.until(lambda: faults.stats["lost_answer"] >= 1 and in_flight(mon))
        faults.answer_loss = 0.0
        read = (waiting.command, waiting.instance)  # now waiting out its 2 s attempt
        sim.arrivals.clear()
        await mon.press("h")
        await mon.until(lambda: sim.state.hold_command)

        def arrived() -> list[tuple[int, int]]:
            return [(r.command, r.instance) for r in map(decode_request, sim.arrivals)]

        await mon.until(lambda: read in arrived(), message="the read was never retried")
        assert arrived()[:2] == [HOLD, read], arrived()  # HOLD first, then the read's retry
        assert arrived().count(HOLD) == 1 and sim.counters.controls == [("hold", True)]
        await mon.until(lambda: "HOLD ON (command)" in mon.text())
