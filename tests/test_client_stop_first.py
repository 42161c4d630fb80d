"""A stop (HOLD ON, servo OFF) never waits behind a read's retries (client/gate.py, client.py).

With one request in flight (``max_in_flight`` 1, the app's default), a HOLD asked while a read's
attempt goes unanswered goes out after that attempt, or beside it after ``stop_wait``; the read
keeps its retries after the HOLD; the HOLD is sent once, whatever comes back (a lost answer is
"outcome unknown", a busy answer a refusal: PROTOCOL.md §10 "Concurrency").

Real UDP on loopback against the simulator; the order is the simulator's own record of the
datagrams that reached it (``RunningSimulator.arrivals``), never a wall-clock threshold.
"""

from __future__ import annotations

import asyncio

import pytest
from sim_helpers import running_sim, wait_until

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient, OutcomeUnknown, Permissions, Unreachable
from hses_tui.client.client import stops_robot
from hses_tui.client.gate import NEW, RETRY, STOP, Gate
from hses_tui.protocol import decode_request
from hses_tui.session import ControllerSession
from hses_tui.sim import Faults, SimConfig

STATUS, HOLD, SERVO = (0x72, 1), (0x83, 1), (0x83, 2)


def _client(sim, timeout: float, retries: int = 2, stop_wait: float = 0.1) -> HSESClient:
    host, port = sim.robot_address
    _, file_port = sim.file_address
    return HSESClient(ClientConfig(host=host, robot_port=port, file_port=file_port, timeout=timeout,
                                   retries=retries, retry_delay=0.0, stop_wait=stop_wait),
                      permissions=Permissions(control=True))


def arrived(sim) -> list[tuple[int, int]]:
    """(command, instance) of every robot-port request that reached the simulator, in order."""
    return [(r.command, r.instance) for r in map(decode_request, sim.arrivals)]


@pytest.mark.parametrize("stop_wait", [60.0, 0.1], ids=["after-the-attempt", "beside-it"])
async def test_hold_arrives_before_the_reads_second_attempt_and_is_sent_once(stop_wait: float) -> None:
    # Every answer is lost (the controller executes, nothing comes back): the read times out
    # on each of its 3 attempts, the HOLD's outcome is unknown.
    faults = Faults(answer_loss=1.0)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        sim.state.set_mode("PLAY", remote=True)
        async with _client(sim, timeout=1.5, stop_wait=stop_wait) as client:
            channel = client._robot
            in_flight: list[int] = []  # exchanges open on the robot port at each datagram sent
            channel.on_send = lambda _: in_flight.append(sum(len(p.in_flight) for p in channel.ports))
            read = asyncio.create_task(client.read_status())
            await wait_until(lambda: arrived(sim) == [STATUS])  # the first attempt is out
            hold = asyncio.create_task(client.set_hold(True))
            await wait_until(lambda: sim.state.hold_command, timeout=10)
            if stop_wait < 1.5:
                # Sent beside the read's attempt, before that attempt timed out.
                assert client.stats.timeouts == 0 and not read.done()
            with pytest.raises(OutcomeUnknown):
                await hold
            with pytest.raises(Unreachable):
                await read  # the read kept its retries after the HOLD
    assert arrived(sim) == [STATUS, HOLD, STATUS, STATUS]
    assert sim.counters.controls == [("hold", True)] and client.stats.retries == 2
    # Beside the attempt, the HOLD is the one over the limit; the retry waits for it to end.
    assert in_flight == ([1, 2, 1, 1] if stop_wait < 1.5 else [1, 1, 1, 1])


async def test_a_busy_answer_to_an_early_hold_is_a_refusal_and_not_resent() -> None:
    # The read's attempt is lost; the controller then answers "processing another command"
    # (D8F1) to what comes, as a real one may when a second datagram arrives (§10).
    faults = Faults(request_loss=1.0)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        async with _client(sim, timeout=3.0, retries=1) as client:
            session = ControllerSession("cell", client)
            read = asyncio.create_task(client.read_status())
            await wait_until(lambda: faults.stats["lost_request"] == 1)
            faults.request_loss, faults.error_everything, faults.error_code = 0.0, 1.0, 0xD8F1
            outcome = await session.actions.control("HOLD", lambda: client.set_hold(True))
            assert not read.done()  # the HOLD went out beside the read's attempt, not after it
            assert not outcome.done and not outcome.unknown and outcome.severity == "error"
            assert "busy" in outcome.text, outcome.text
            with pytest.raises(P.ControllerError):
                await read  # its retry is refused as busy too: a read's refusal is not retried
    assert arrived(sim) == [HOLD, STATUS]  # the HOLD once; the first STATUS never arrived
    assert not sim.state.hold_command


async def test_servo_off_goes_first_a_retry_keeps_its_place_and_hold_off_waits_its_turn() -> None:
    faults = Faults(answer_loss=1.0)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        async with _client(sim, timeout=1.0, retries=1, stop_wait=60.0) as client:
            read = asyncio.create_task(client.read_status())
            await wait_until(lambda: arrived(sim) == [STATUS])
            release = asyncio.create_task(client.set_hold(False))
            await wait_until(lambda: client._slots._queues[NEW])  # queued behind the attempt
            servo_off = asyncio.create_task(client.set_servo(False))
            results = await asyncio.gather(read, release, servo_off, return_exceptions=True)
    assert [type(r) for r in results] == [Unreachable, OutcomeUnknown, OutcomeUnknown]
    # Servo OFF first; then the read's retry (its read came first), then HOLD OFF.
    assert arrived(sim) == [STATUS, SERVO, STATUS, HOLD]


def test_only_hold_on_and_servo_off_are_stops() -> None:
    assert stops_robot(P.set_hold(True)) and stops_robot(P.set_servo(False))
    assert not any(stops_robot(op) for op in (P.set_hold(False), P.set_servo(True), P.start_job(),
                                              P.alarm_reset(), P.set_hlock(True), P.read_status()))


async def test_the_gate_serves_stops_then_retries_then_new_requests_each_in_order() -> None:
    gate = Gate(1)
    assert gate.take_now()
    order: list[str] = []

    async def taker(name: str, rank: int, wait: float = float("inf")) -> None:
        await gate.take(rank, wait)
        order.append(name)

    tasks = []
    for name, rank in [("new 1", NEW), ("retry 1", RETRY), ("stop 1", STOP), ("new 2", NEW),
                       ("stop 2", STOP), ("retry 2", RETRY)]:
        tasks.append(asyncio.create_task(taker(name, rank)))
        await wait_until(lambda: sum(map(len, gate._queues)) == len(tasks))
    for served in range(1, 7):
        gate.give()
        await wait_until(lambda: len(order) == served)
    await asyncio.gather(*tasks)
    assert order == ["stop 1", "stop 2", "retry 1", "retry 2", "new 1", "new 2"]
    gate.give()
    # A stop told to wait 0 goes out beside the one in flight; a second one waits for a slot.
    assert gate.take_now()
    early = [asyncio.create_task(taker("early", STOP, 0.0)),
             asyncio.create_task(taker("next", STOP, 0.0))]
    await wait_until(lambda: order[-1] == "early")
    assert gate._queues[STOP] and not gate.take_now()
    gate.give()  # the one in flight ends: the overdraft is paid back, nothing more passes
    assert order[-1] == "early" and gate._queues[STOP]
    gate.give()  # the early stop ends: the next one passes
    await asyncio.gather(*early)
    assert order[-1] == "next"
    gate.give()
    assert gate.take_now() and not gate.take_now()


async def test_a_stop_cancelled_while_queued_leaves_the_gate_whole() -> None:
    gate = Gate(1)
    assert gate.take_now()
    stop = asyncio.create_task(gate.take(STOP, 60.0))
    await wait_until(lambda: gate._queues[STOP])
    stop.cancel()
    await asyncio.gather(stop, return_exceptions=True)
    assert not gate._queues[STOP]
    gate.give()
    assert gate.take_now() and not gate.take_now()
