"""Fault injection of the UDP layer, over real loopback UDP. Absence of an answer is proven with a probe:
after the fault is switched off, the next datagram to arrive must be the probe's answer."""

from __future__ import annotations

import asyncio

from hses_tui.protocol import (LAST_BLOCK, Service, VarType, decode_answer, file_ack, file_request, read_status,
                               write_variable)
from hses_tui.sim import Faults, SimConfig, Simulator

from sim_helpers import UDPPeer, running_sim, udp_peer, wait_until


def status(rid: int) -> bytes:
    return read_status().request(rid).encode()


async def probe(peer: UDPPeer, rid: int = 200) -> None:
    """The next datagram is the answer to a fresh request: nothing else was in flight."""
    answer = decode_answer(await peer.exchange(status(rid)))
    assert answer.request_id == rid


async def test_loss_drops_requests() -> None:
    async with running_sim(faults=Faults(loss=1.0)) as running, udp_peer(running.robot_address) as peer:
        peer.send(write_variable(VarType.B, 5, 77).request(1).encode())
        await wait_until(lambda: running.faults.stats["lost_request"] == 1)
        running.faults.loss = 0.0
        await probe(peer)
        assert running.counters.writes == [] and running.state.b[5] != 77


async def test_answer_loss_alone_applies_the_write() -> None:
    async with running_sim(faults=Faults(answer_loss=1.0)) as running, udp_peer(running.robot_address) as peer:
        peer.send(write_variable(VarType.B, 5, 77).request(1).encode())
        await wait_until(lambda: running.faults.stats["lost_answer"] == 1)
        running.faults.answer_loss = None
        await probe(peer)
        assert running.counters.writes == [("B005", 77)]  # applied once, its answer lost


async def test_stray_answers_carry_old_request_ids() -> None:
    async with running_sim(faults=Faults(stray=1.0)) as running, udp_peer(running.robot_address) as peer:
        assert decode_answer(await peer.exchange(status(1))).request_id == 1  # nothing earlier to repeat
        peer.send(status(2))
        assert [decode_answer(await peer.recv()).request_id for _ in range(2)] == [1, 2]
        assert running.faults.stats["stray"] == 1


async def test_duplicate_corrupt_truncate() -> None:
    clean = Simulator(SimConfig(motion=False)).handle_robot(status(3), ("127.0.0.1", 1))[0]
    async with running_sim(faults=Faults(duplicate=1.0)) as running, udp_peer(running.robot_address) as peer:
        assert await peer.exchange(status(3)) == clean
        assert await peer.recv() == clean  # the same answer twice
        assert running.counters.executed[(0x72, 0x01)] == 1  # executed once, answered twice
    corrupted = []
    for _ in range(2):  # the same seed flips the same bit
        async with running_sim(faults=Faults(corrupt=1.0, seed=5)) as running, udp_peer(running.robot_address) as p:
            corrupted.append(await p.exchange(status(3)))
    assert corrupted[0] == corrupted[1] != clean and len(corrupted[0]) == len(clean)
    async with running_sim(faults=Faults(truncate=1.0)) as running, udp_peer(running.robot_address) as peer:
        cut = await peer.exchange(status(3))
        assert len(cut) < len(clean) and clean.startswith(cut)


async def test_reorder() -> None:
    faults = Faults(reorder=1.0, reorder_hold_ms=10_000)  # held until the next answer goes out
    async with running_sim(faults=faults) as running, udp_peer(running.robot_address) as peer:
        peer.send(status(1))
        await wait_until(lambda: running.faults.stats["reordered"] == 1)
        peer.send(status(2))
        assert [decode_answer(await peer.recv()).request_id for _ in range(2)] == [2, 1]


async def test_delay_jitter_and_service_time_keep_answers_intact() -> None:
    faults = Faults(delay_ms=5, jitter_ms=5, service_ms=2)
    async with running_sim(faults=faults) as running, udp_peer(running.robot_address) as peer:
        for rid in range(1, 6):
            peer.send(status(rid))
        ids = sorted([decode_answer(await peer.recv()).request_id for _ in range(5)])
        assert ids == [1, 2, 3, 4, 5]
        assert running.counters.executed[(0x72, 0x01)] == 5


async def test_delay_spike_lets_a_later_answer_overtake() -> None:
    faults = Faults(spike=1.0, spike_ms=60_000)
    async with running_sim(faults=faults) as running, udp_peer(running.robot_address) as peer:
        peer.send(status(1))
        await wait_until(lambda: running.faults.stats["spiked"] == 1)
        running.faults.spike = 0.0
        await probe(peer)  # answer 1 is still on its way


async def test_service_time_serves_one_at_a_time_in_order() -> None:
    async with running_sim(faults=Faults(service_ms=3, service_serial=True)) as running, udp_peer(running.robot_address) as peer:
        for rid in range(1, 8):
            peer.send(status(rid))
        assert [decode_answer(await peer.recv()).request_id for _ in range(7)] == list(range(1, 8))


async def test_error_everything_executes_nothing() -> None:
    async with running_sim(faults=Faults(error_everything=1.0, error_code=0xFFF6)) as running, \
            udp_peer(running.robot_address) as peer, udp_peer(running.file_address) as fpeer:
        a = decode_answer(await peer.exchange(write_variable(VarType.B, 5, 77).request(4).encode()))
        assert (a.status, a.code, a.request_id, a.data) == (0x1F, 0xFFF6, 4, b"")
        f = decode_answer(await fpeer.exchange(file_request(Service.FILE_LIST, 5, b"*.JBI")))
        assert (f.status, f.code) == (0x1F, 0xFFF6)
        assert running.counters.writes == []


async def test_file_port_silent_only() -> None:
    async with running_sim(faults=Faults(file_port_silent=True)) as running, \
            udp_peer(running.robot_address) as peer, udp_peer(running.file_address) as fpeer:
        fpeer.send(file_request(Service.FILE_LIST, 1, b"*.JBI"))
        await probe(peer)  # the robot port still answers
        await wait_until(lambda: running.faults.stats["silent_drop"] == 1)
        running.faults.file_port_silent = False
        answer = decode_answer(await fpeer.exchange(file_request(Service.FILE_LIST, 2, b"*.JBI")))
        assert answer.request_id == 2 and answer.ok


async def test_silent_and_restart_abort_transfers() -> None:
    async with running_sim() as running, udp_peer(running.robot_address) as peer, \
            udp_peer(running.file_address) as fpeer:
        running.state.files.put("BIG.DAT", b"z" * 2000)
        first = decode_answer(await fpeer.exchange(file_request(Service.FILE_SAVE, 9, b"BIG.DAT")))
        assert first.block == 1
        running.silent = True
        peer.send(status(1))
        await wait_until(lambda: running.faults.stats["silent_drop"] == 1)
        running.silent = False
        await probe(peer)
        running.state.set_mode("PLAY", remote=True)
        running.state.servo = True
        restart = asyncio.create_task(running.restart(silent_for=0.2, power_cycle=True))
        await wait_until(lambda: running.silent)
        peer.send(status(2))
        await restart
        assert not running.silent and not running.state.servo  # a power cycle turns the servo off
        await probe(peer, 201)  # the request sent while restarting got no answer
        fpeer.send(file_ack(Service.FILE_SAVE, 9, 1))  # the transfer did not survive the restart
        answer = decode_answer(await fpeer.exchange(file_request(Service.FILE_LIST, 10, b"*.DAT")))
        assert answer.request_id == 10 and answer.block & LAST_BLOCK


async def _answered_ids(seed: int) -> list[int]:
    async with running_sim(faults=Faults(loss=0.5, seed=seed)) as running, udp_peer(running.robot_address) as peer:
        for rid in range(1, 41):
            peer.send(status(rid))
        await wait_until(lambda: running.counters.received + running.faults.stats["lost_request"] == 40)
        running.faults.loss = 0.0
        peer.send(status(250))
        ids = []
        while not ids or ids[-1] != 250:
            ids.append(decode_answer(await peer.recv()).request_id)
        return ids[:-1]


async def test_faults_are_seeded() -> None:
    first, second, other = await _answered_ids(7), await _answered_ids(7), await _answered_ids(8)
    assert first == second != other
    assert 0 < len(first) < 40


async def test_serve_advances_time_when_motion_is_on() -> None:
    async with running_sim(SimConfig.demo_preset()) as running, udp_peer(running.robot_address) as peer:
        start = list(running.state.group("R1").pulse)

        async def moved() -> bool:
            await peer.exchange(status(1))
            return running.state.group("R1").pulse != start

        await wait_until(moved)


async def test_late_duplicate_repeats_an_answer_after_the_next_one() -> None:
    """``late_duplicate``: the copy comes ``late_duplicate_ms`` later, after newer answers."""
    faults = Faults(late_duplicate=1.0, late_duplicate_ms=(1000.0, 1200.0))
    async with running_sim(faults=faults) as running, udp_peer(running.robot_address) as peer:
        first = await peer.exchange(status(1))
        running.faults.late_duplicate = 0.0
        second = await peer.exchange(status(2))  # answered at once: ahead of the copy
        assert decode_answer(second).request_id == 2
        assert faults.stats["late_duplicates_due"] == 0  # the copy is still on its way
        copy = await peer.recv(5.0)
        assert copy == first
        assert faults.stats["late_duplicated"] == 1 and faults.stats["late_duplicates_due"] == 1
