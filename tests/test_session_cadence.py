"""The poller's cadence counts from a round's start (issue 9 follow-up 4): the next round is due at
start + interval, at once after a round longer than the interval, and never a burst to catch up.

The session's clock is a FixedClock that a registered read moves on, so a round "takes" as long as
the test says; the reads themselves go over loopback UDP to the simulator. Nothing is timed."""

from __future__ import annotations

import asyncio

from sim_helpers import running_sim, wait_until

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.protocol import VarType
from hses_tui.session import FixedClock, Poller
from hses_tui.sim import SimConfig


def _client(sim) -> HSESClient:
    host, port = sim.robot_address
    _, file_port = sim.file_address
    return HSESClient(ClientConfig(host=host, robot_port=port, file_port=file_port, timeout=0.5,
                                   retries=1, retry_delay=0.0), permissions=Permissions())


async def test_the_next_round_is_due_one_interval_after_the_last_round_started() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            clock = FixedClock(monotonic=1000.0)
            poller = Poller(client, lambda update: None, clock, interval=10.0)
            starts: list[float] = []

            async def slow_page(c):
                starts.append(clock.monotonic())
                await c.read_range(VarType.B, 0, 16)
                clock.advance(4.0)  # this round "took" 4 s of the 10 s interval
                return None

            poller.register("variables", slow_page)
            task = asyncio.create_task(poller.run())
            try:
                await wait_until(lambda: poller.next_round_at is not None)
                # Due 10 s after the round started (1000 + 10), not 10 s after it ended (1014).
                assert poller.next_round_at == 1010.0 and clock.monotonic() == 1004.0
                assert poller.rounds == 1
            finally:
                task.cancel()
                await asyncio.gather(task, return_exceptions=True)


async def test_a_round_longer_than_the_interval_is_followed_at_once_without_a_burst() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        async with _client(sim) as client:
            clock = FixedClock(monotonic=1000.0)
            # 10 s, the longest interval: with the old wait of one interval after the round, a
            # second round could not come within the 5 s deadline below.
            poller = Poller(client, lambda update: None, clock, interval=10.0)
            took = {"first": 35.0}  # the first round takes 3.5 intervals, the later ones nothing

            async def page(c):
                await c.read_range(VarType.B, 0, 16)
                clock.advance(took.pop("first", 0.0))
                return None

            poller.register("variables", page)
            task = asyncio.create_task(poller.run())
            try:
                await wait_until(lambda: poller.rounds >= 2, timeout=5.0,
                                 message="the round after a long one did not start at once")
                # The second round started at 1035 and took nothing: the next is due at 1045,
                # one interval later, not at once again to catch up on the three missed rounds.
                await wait_until(lambda: poller.next_round_at == 1045.0)
                assert poller.rounds == 2
                assert poller.next_round_at > clock.monotonic()
            finally:
                task.cancel()
                await asyncio.gather(task, return_exceptions=True)
