"""Late duplicate answers (issue 9 item 1): a copy of an earlier answer, delivered 0.1-2 s late,
never becomes the answer to a later request, on the robot port and on the file port.

30 % of answers are repeated late, by the simulator's own fault (``Faults.late_duplicate``) and,
so the proof does not rest on our own fault code, by an independent proxy in front of it
(reliability/proxy.py). Every value read is compared with the simulator's state; every address
holds a different value, so an answer taken for the wrong request shows. The full-sized form
(100,000 reads, copies up to 10 s late) is in the fault matrix (reliability/late.py).
"""

from __future__ import annotations

import asyncio
import contextlib
import random
import struct
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import late  # noqa: E402
from hses_tui.client import ClientConfig, HSESClient, Permissions  # noqa: E402
from hses_tui.protocol import AnswerPacket, Division, VarType, read_variable  # noqa: E402
from hses_tui.sim import Faults, SimConfig  # noqa: E402
from sim_helpers import running_sim, wait_until  # noqa: E402

DELAY_MS = (100.0, 2000.0)
# A controller takes ~10 ms per request; 0.5 ms keeps the test short while a request still
# spends most of its time waiting for its answer, where a copy can meet it.
SERVICE_MS = 0.5


def discarded(stats) -> int:
    return stats.discarded_duplicate + stats.discarded_late + stats.discarded_foreign


@pytest.mark.parametrize("proxy", [False, True], ids=["sim fault", "independent proxy"])
async def test_reads_of_every_type_never_take_a_late_copy(proxy: bool) -> None:
    """Single and plural reads of B, I, D, R, S, P, BP, EX, M and IO, four readers at once."""
    async with late.late_setup(0.30, DELAY_MS, seed=11, proxy=proxy, service_ms=SERVICE_MS,
                               max_in_flight=4) as (sim, client, source):
        truth = await late.baseline(sim, client)
        f = await late.read_many(sim, client, truth, reads=8000, seed=3, source=source, parallel=4)
        copies = late.copies_sent(source)
        stats = client.stats
    assert f["wrong values"] == 0, f
    assert f["reads completed"] == f["reads"] >= 8000 and f["state changed"] == 0, f
    assert f["copies still pending"] == 0, f
    # The copies did reach the client and were thrown away (not merely never sent).
    assert copies > 600 and discarded(stats) >= 0.9 * copies, (copies, stats)


@pytest.mark.parametrize("proxy", [False, True], ids=["sim fault", "independent proxy"])
async def test_a_burst_of_single_reads_never_takes_a_late_copy(proxy: bool) -> None:
    """Eight reads in flight at once: eight ids open at every moment for a copy to hit."""
    async with late.late_setup(0.30, DELAY_MS, seed=5, proxy=proxy, service_ms=SERVICE_MS,
                               max_in_flight=8) as (sim, client, source):
        truth = await late.baseline(sim, client)
        rng = random.Random(1)
        keys = [k for k in truth if k[0] in ("B", "I", "D", "R", "M")]
        wrong = rounds = 0
        while rounds < 20 or late.copies_pending(source):
            rounds += 1
            if rounds == 20:
                late.stop_copying(source)  # then read on until every copy has arrived
            assert rounds < 1000, "copies never all sent"
            batch = [rng.choice(keys) for _ in range(240)]
            got = await client.gather(read_variable(VarType[var], index) for var, index in batch)
            wrong += sum(value != truth[key] for value, key in zip(got, batch))
        copies, stats = late.copies_sent(source), client.stats
    assert wrong == 0
    assert copies > 600 and discarded(stats) >= 0.9 * copies, (copies, stats)


@pytest.mark.parametrize("proxy", [False, True], ids=["sim fault", "independent proxy"])
async def test_file_transfers_never_take_a_late_copy(proxy: bool) -> None:
    async with late.late_setup(0.30, DELAY_MS, seed=2, proxy=proxy,
                               service_ms=SERVICE_MS) as (sim, client, source):
        contents = late.put_files(sim, 60)
        f = await late.read_files(client, contents, transfers=6000, seed=4, source=source)
        copies = late.copies_sent(source)
        stats = client.stats
    assert f.get("wrong files", 0) == 0 and f.get("wrong lists", 0) == 0, f
    assert f["downloads"] + f["lists"] == f["transfers"] >= 6000, f
    assert f["copies still pending"] == 0, f
    assert copies > 600 and discarded(stats) >= 0.9 * copies, (copies, stats)


# -- the answer-fit check: right id and service, wrong size or shape ----------------------------
async def _pending(client, sim):
    """(local address, request id) of the one request in flight."""
    await wait_until(lambda: client._robot._in_flight)
    (rid,) = client._robot._in_flight
    return client._robot.sockname[:2], rid


@contextlib.asynccontextmanager
async def _slow_sim(**client_kw):
    async with running_sim(SimConfig(motion=False), Faults(delay_ms=150)) as sim:
        host, port = sim.robot_address
        client = HSESClient(ClientConfig(host, robot_port=port, file_port=sim.file_address[1],
                                         timeout=1.0, retries=2, **client_kw),
                            Permissions(writes=True))
        async with client:
            yield sim, client


async def test_a_plural_answer_of_another_count_is_not_taken_and_the_real_one_is() -> None:
    async with _slow_sim() as (sim, client):
        for i in range(6):
            sim.state.b[i] = 10 + i
        task = asyncio.ensure_future(client.read_range("B", 0, 6))
        target, rid = await _pending(client, sim)
        # A copy of another plural B read's answer (4 values) with this request's id and service.
        misfit = AnswerPacket(Division.ROBOT, rid, 0xB3, data=struct.pack("<I", 4) + bytes([99] * 4))
        sim.robot.transport.sendto(misfit.encode(), target)
        assert await task == [10, 11, 12, 13, 14, 15]
        assert client.stats.discarded_late == 1
        assert client.stats.retries == 0  # not a failed attempt: the request's own answer came


async def test_a_write_is_not_made_outcome_unknown_by_an_answer_that_does_not_fit() -> None:
    async with _slow_sim() as (sim, client):
        task = asyncio.ensure_future(client.write_range("D", 10, [5, 6, 7]))
        target, rid = await _pending(client, sim)
        misfit = AnswerPacket(Division.ROBOT, rid, 0xB4, data=b"\x03\x00\x00\x00\x00\x00\x00\x00")
        sim.robot.transport.sendto(misfit.encode(), target)
        await task  # "ok": the controller's own answer arrived after the misfit
        assert sim.state.d[10:13] == [5, 6, 7]
        assert [w for w in sim.counters.writes if w[0] == "D010"] == [("D010", 5)]
        assert client.stats.discarded_late == 1
