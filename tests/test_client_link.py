"""Request ids, answer matching, retries, "outcome unknown" and link state over loopback UDP.

The simulator's fault injection (or a forged datagram) creates the condition; the assertions are
on what the client returned and on what the simulator executed.
"""

from __future__ import annotations

import asyncio
import contextlib

import pytest
from sim_helpers import running_sim, wait_until

from hses_tui import protocol as P
from hses_tui.client import (ClientConfig, HSESClient, LinkState, OutcomeUnknown, Permissions,
                             Unreachable)
from hses_tui.sim import Faults, SimConfig


@contextlib.asynccontextmanager
async def connected(faults: Faults | None = None, *, writes=False, control=False, **client_kw):
    async with running_sim(SimConfig(motion=False), faults) as sim:
        host, port = sim.robot_address
        _, file_port = sim.file_address
        kw = {"timeout": 0.2, "retries": 2, "retry_delay": 0.0, **client_kw}
        client = HSESClient(ClientConfig(host, robot_port=port, file_port=file_port, **kw),
                            Permissions(writes=writes, control=control))
        async with client:
            yield sim, client


def local_address(client: HSESClient) -> tuple[str, int]:
    return client._robot.sockname[:2]


async def test_read_retries_are_counted_and_exhaust_to_unreachable() -> None:
    async with connected(Faults(robot_port_silent=True), retries=3) as (sim, client):
        with pytest.raises(Unreachable, match="after 4 attempt"):
            await client.read_status()
        assert sim.faults.stats["silent_drop"] == 4  # 1 + 3 retries, each a datagram
        assert client.stats.retries == 3 and client.stats.timeouts == 4
        assert client.stats.sent == 4


async def test_write_is_sent_once_and_reports_outcome_unknown() -> None:
    async with connected(Faults(robot_port_silent=True), writes=True, retries=5) as (sim, client):
        with pytest.raises(OutcomeUnknown) as caught:
            await client.write_variable("B", 5, 77)
        message = str(caught.value)
        assert "may or may not have been executed" in message and "NOT resent" in message
        assert sim.faults.stats["silent_drop"] == 1 and client.stats.retries == 0


async def test_control_with_lost_answer_executed_exactly_once() -> None:
    # The answer comes back after the timeout: the command ran, the client says "unknown",
    # never resends, and the late answer is discarded, not taken for the next request's.
    async with connected(Faults(delay_ms=400), control=True, retries=3) as (sim, client):
        sim.state.set_mode("PLAY", remote=True)
        with pytest.raises(OutcomeUnknown):
            await client.set_servo(True)
        await wait_until(lambda: client.stats.discarded_late == 1)
        assert sim.counters.controls.count(("servo", True)) == 1
        assert sim.state.servo


async def test_late_answers_are_never_returned_for_another_request() -> None:
    async with connected(Faults(delay_ms=300), retries=0) as (sim, client):
        sim.state.b[1], sim.state.b[2] = 11, 22
        with pytest.raises(Unreachable):
            await client.read_variable("B", 1)
        sim.faults.delay_ms = 0
        # The late B001 answer (value 11) arrives while these are in flight: every read must
        # still return its own value.
        values = [await client.read_variable("B", 2) for _ in range(20)]
        await wait_until(lambda: client.stats.discarded_late == 1)
        assert values == [22] * 20


async def test_duplicated_answers_are_discarded_and_counted() -> None:
    async with connected(Faults(duplicate=1.0)) as (sim, client):
        for i in range(10):
            sim.state.d[i] = 1000 + i
        assert [await client.read_variable("D", i) for i in range(10)] == [1000 + i for i in range(10)]
        await wait_until(lambda: client.stats.discarded_duplicate >= 9)
        assert client.stats.answered == 10


async def test_foreign_and_malformed_datagrams_are_discarded() -> None:
    async with connected(Faults(delay_ms=80)) as (sim, client):
        sim.state.b[3] = 33
        task = asyncio.ensure_future(client.read_variable("B", 3))
        await wait_until(lambda: client._robot._in_flight)
        (pending_id,) = client._robot._in_flight
        forged = P.AnswerPacket(P.Division.ROBOT, pending_id, 0x8E, data=bytes([99])).encode()
        # 1. the right id from another address
        loop = asyncio.get_running_loop()
        stranger, _ = await loop.create_datagram_endpoint(asyncio.DatagramProtocol,
                                                          local_addr=("127.0.0.1", 0))
        local_addr = local_address(client)
        stranger.sendto(forged, local_addr)
        # 2. from the controller's address: a wrong id, garbage, the wrong division
        sim.robot.transport.sendto(
            P.AnswerPacket(P.Division.ROBOT, (pending_id % 255) + 1, 0x8E, data=b"\x63").encode(),
            local_addr)
        sim.robot.transport.sendto(b"YERC garbage that is not HSES", local_addr)
        sim.robot.transport.sendto(
            P.AnswerPacket(P.Division.FILE, pending_id, 0x8E, data=b"\x63").encode(), local_addr)
        assert await task == 33
        stranger.close()
        assert client.stats.discarded_foreign == 3 and client.stats.discarded_malformed == 1


async def test_request_ids_wrap_and_never_collide_in_flight() -> None:
    async with connected(Faults(service_ms=0.5), max_in_flight=8) as (sim, client):
        for i in range(100):
            sim.state.i[i] = i * 3 - 150
        seen: list[int] = []
        in_flight_max = 0

        def on_send(datagram: bytes) -> None:
            nonlocal in_flight_max
            request = P.decode_request(datagram)
            seen.append(request.request_id)
            in_flight_max = max(in_flight_max, len(client._robot._in_flight))

        client._robot.on_send = on_send
        indexes = [i % 100 for i in range(600)]
        values = await client.gather(P.read_variable(P.VarType.I, i) for i in indexes)
        assert values == [i * 3 - 150 for i in indexes]
        assert 1 <= min(seen) and max(seen) == 255 and 0 not in seen  # wrapped through 1..255
        assert in_flight_max == 8  # a burst, but never more than max_in_flight


async def test_one_request_in_flight_by_default() -> None:
    async with connected(Faults(service_ms=1)) as (sim, client):
        peak = 0

        def on_send(datagram: bytes) -> None:
            nonlocal peak
            peak = max(peak, len(client._robot._in_flight))

        client._robot.on_send = on_send
        await client.gather([P.read_status()] * 10)
        assert peak == 1


async def test_link_state_online_timing_out_offline_and_back() -> None:
    async with connected(retries=0, timeout=0.05) as (sim, client):
        changes: list[tuple[LinkState, LinkState]] = []
        client.add_link_listener(lambda old, new: changes.append((old, new)))
        assert client.link is LinkState.OFFLINE  # nothing heard yet
        await client.read_status()
        assert client.link is LinkState.ONLINE and client.stats.last_ok is not None
        assert client.stats.rtt_last_ms is not None and client.stats.rtt_avg_ms is not None
        sim.silent = True
        with pytest.raises(Unreachable):
            await client.read_status()
        assert client.link is LinkState.TIMING_OUT
        for _ in range(2):
            with pytest.raises(Unreachable):
                await client.read_status()
        # Three misses in a row, and OFFLINE once they span offline_quiet (a lossy link that
        # still answers most reads stays TIMING OUT instead of flipping).
        await wait_until(lambda: client.link is LinkState.OFFLINE, 3.0)
        sim.silent = False
        await client.read_status()
        # Hysteresis (issue 10 item 3): one answer after a bad spell is heard, not yet ONLINE.
        assert client.link is LinkState.TIMING_OUT
        reads = 1

        async def online() -> bool:
            nonlocal reads
            await client.read_status()
            reads += 1
            return client.link is LinkState.ONLINE

        await wait_until(online, 5.0)
        assert reads >= 3  # online_after answers in a row, and settle seconds without a timeout
        assert changes == [(LinkState.OFFLINE, LinkState.ONLINE),
                           (LinkState.ONLINE, LinkState.TIMING_OUT),
                           (LinkState.TIMING_OUT, LinkState.OFFLINE),
                           (LinkState.OFFLINE, LinkState.TIMING_OUT),
                           (LinkState.TIMING_OUT, LinkState.ONLINE)]


async def test_controller_restart_mid_poll_recovers_without_reopening() -> None:
    async with connected(retries=1, timeout=0.05) as (sim, client):
        await client.read_status()
        restart = asyncio.ensure_future(sim.restart(silent_for=0.3))
        await wait_until(lambda: sim.silent)
        with pytest.raises(Unreachable):
            await client.read_status()
        await restart
        status = await client.read_status()
        assert status == P.Status(*sim.state.status_words())
        assert client.link is LinkState.TIMING_OUT  # heard again; ONLINE once steady
        await wait_until(lambda: client.read_status(), 1.0)
        await wait_until(lambda: _read_then(client, lambda: client.link is LinkState.ONLINE), 5.0)


async def _read_then(client: HSESClient, check) -> bool:
    await client.read_status()
    return check()


async def test_closed_client_refuses_cleanly() -> None:
    async with connected() as (sim, client):
        pass
    with pytest.raises(RuntimeError, match="not open"):
        await client.read_status()


def _with_data(answer: bytes, data: bytes) -> bytes:
    """The same answer header with another data part (and a matching size field)."""
    return answer[:6] + len(data).to_bytes(2, "little") + answer[8:32] + data


async def test_garbled_read_answer_is_one_failed_attempt() -> None:
    async with connected(retries=2) as (sim, client):
        original = sim._sendto
        spoiled = []

        def spoil_first(port, answer, addr):
            if not spoiled:
                spoiled.append(answer)
                answer = _with_data(answer, answer[32:] + b"\x00")  # 9 bytes for an 8-byte status
            original(port, answer, addr)

        sim._sendto = spoil_first
        status = await client.read_status()
        assert status == P.Status(*sim.state.status_words())
        # An answer that does not fit its request is not taken (it may be a late copy of
        # another answer, issue 9): counted as late, the read waits out its deadline and retries.
        assert client.stats.discarded_late == 1 and client.stats.retries == 1


async def test_garbled_write_answer_is_outcome_unknown_not_refused() -> None:
    async with connected(writes=True) as (sim, client):
        original = sim._sendto
        sim._sendto = lambda port, answer, addr: original(port, _with_data(answer, b"\x01\x02\x03"), addr)
        with pytest.raises(OutcomeUnknown, match="could not be understood"):
            await client.write_range("D", 10, [5, 6, 7])  # a plural write: 0 or 4 bytes expected
        assert sim.state.d[10:13] == [5, 6, 7]
        assert [w for w in sim.counters.writes if w[0] == "D010"] == [("D010", 5)]
        assert client.stats.retries == 0


async def test_a_silent_file_port_does_not_take_the_link_offline(tmp_path) -> None:
    from hses_tui.client import TransferError

    async with connected(Faults(file_port_silent=True), file_timeout=0.05) as (sim, client):
        await client.read_status()
        with pytest.raises((Unreachable, TransferError)):
            await client.download("MASTER.JBI", tmp_path)
        assert client.stats.timeouts >= 3  # counted...
        assert client.link is LinkState.ONLINE  # ...but the robot port is what the link shows
