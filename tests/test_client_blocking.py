"""The blocking driver (hses_tui/client/blocking.py) keeps the client's rules on a blocking socket.

Real UDP on loopback. The simulator serves from this test's event loop, so the blocking client
runs in a worker thread (``asyncio.to_thread``), as a poller thread or a script would.
Every value read is compared with the simulator's state (every address holds a different value),
and what was sent is read from the simulator's counters.
"""

from __future__ import annotations

import asyncio
import random
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from hses_tui import protocol as P  # noqa: E402
from hses_tui.client import ClientConfig, NotPermitted, OutcomeUnknown, Permissions, Unreachable  # noqa: E402
from hses_tui.client.blocking import BlockingClient, run  # noqa: E402
from hses_tui.sim import Faults, SimConfig  # noqa: E402
from reliability.late import seed_all, state_truth  # noqa: E402
from tests.sim_helpers import LOOPBACK, running_sim, wait_until  # noqa: E402

SCALARS = ("B", "I", "D", "R", "M", "IO")


def blocking(sim, permissions: Permissions | None = None, **config) -> BlockingClient:
    config.setdefault("timeout", 0.5)
    return BlockingClient(ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                                       file_port=sim.file_address[1], **config), permissions)


def first(var: str) -> int:
    return 1 if var == "IO" else 0


async def test_single_plural_and_burst_reads_equal_the_simulators_state() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        seed_all(sim)

        def read_all(client: BlockingClient) -> tuple[dict, dict, list]:
            singles = {(v, first(v) + k): run(client.read_variable(v, first(v) + k))
                       for v in SCALARS for k in range(0, 40, 7)}
            ranges = {v: run(client.read_range(v, first(v), 40)) for v in SCALARS}
            burst = run(client.gather([P.read_status()] + [
                P.read_variable(P.VarType[v], first(v) + k) for v in SCALARS for k in range(3)]))
            return singles, ranges, burst

        with blocking(sim, max_in_flight=8) as client:
            singles, ranges, burst = await asyncio.to_thread(read_all, client)
            stats = client.stats
    for (var, index), value in singles.items():
        assert value == state_truth(sim, var, index), (var, index)
    for var, values in ranges.items():
        assert values == [state_truth(sim, var, first(var) + k) for k in range(40)], var
    assert isinstance(burst[0], P.Status)
    want = [state_truth(sim, v, first(v) + k) for v in SCALARS for k in range(3)]
    assert burst[1:] == want
    assert stats.timeouts == stats.retries == stats.discarded == 0


async def test_a_write_is_refused_before_anything_is_sent() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        with blocking(sim) as client:
            with pytest.raises(NotPermitted):
                await asyncio.to_thread(run, client.write_variable("B", 3, 7))
            with pytest.raises(NotPermitted):
                await asyncio.to_thread(run, client.set_servo(True))
        assert sim.counters.received == 0 and client.stats.sent == 0
        assert sim.state.get_variable("B", 3) != 7 and not sim.counters.controls


async def test_a_write_whose_answer_is_lost_is_sent_once_and_reported_unknown() -> None:
    faults = Faults(answer_loss=1.0, request_loss=0.0)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        with blocking(sim, Permissions(writes=True), timeout=0.2, retries=3) as client:
            with pytest.raises(OutcomeUnknown) as refused:
                await asyncio.to_thread(run, client.write_variable("D", 5, 123456))
            assert "NOT resent" in str(refused.value)
        assert sim.counters.received == 1 and client.stats.sent == 1
        assert sim.counters.writes == [("D005", 123456)]  # applied, once: hence 'outcome unknown'
        assert client.stats.retries == 0


async def test_a_read_whose_answers_are_lost_is_retried_then_unreachable() -> None:
    faults = Faults(answer_loss=1.0, request_loss=0.0)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        with blocking(sim, timeout=0.1, retries=2, retry_delay=0.0) as client:
            with pytest.raises(Unreachable):
                await asyncio.to_thread(run, client.read_variable("B", 1))
        assert sim.counters.received == 3 and client.stats.retries == 2
        assert client.stats.timeouts == 3


async def test_reads_with_lost_answers_are_retried_and_right() -> None:
    faults = Faults(answer_loss=0.3, request_loss=0.0, seed=4)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        seed_all(sim)
        rng = random.Random(2)
        keys = [(v, first(v) + k) for v in SCALARS for k in range(40)]
        picks = [rng.choice(keys) for _ in range(150)]
        with blocking(sim, timeout=0.05, retries=8, retry_delay=0.0, max_in_flight=4) as client:
            def read() -> tuple[list, list]:
                one = [run(client.read_variable(*key)) for key in picks[:75]]
                burst = run(client.gather(P.read_variable(P.VarType[v], i) for v, i in picks[75:]))
                return one, burst
            one, burst = await asyncio.to_thread(read)
    assert one + burst == [state_truth(sim, *key) for key in picks]
    assert client.stats.retries > 10


async def test_late_duplicate_answers_are_never_taken_for_a_later_request() -> None:
    """30 % of answers copied 50-600 ms late, over and over the same few addresses."""
    faults = Faults(late_duplicate=0.3, late_duplicate_ms=(50.0, 600.0), seed=9)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        seed_all(sim)
        rng = random.Random(5)
        keys = [(v, first(v) + k) for v in SCALARS for k in range(6)]
        picks = [rng.choice(keys) for _ in range(1500)]
        # The default id_reuse_age (12 s) and a few hundred requests a second: ports rotate.
        with blocking(sim, timeout=0.5, max_in_flight=4) as client:
            def read() -> list:
                got = [run(client.read_variable(*key)) for key in picks[:1000]]
                return got + run(client.gather(P.read_variable(P.VarType[v], i)
                                               for v, i in picks[1000:]))
            got = await asyncio.to_thread(read)
            ports = len(client._robot.ports)
            await wait_until(lambda: faults.stats["late_duplicates_due"] == faults.stats["late_duplicated"],
                             timeout=10.0, message="late copies still due")
            client.drain()  # the copies nobody waited for: read and counted, not delivered
            stats = client.stats
    wrong = [(key, value) for key, value in zip(picks, got) if value != state_truth(sim, *key)]
    assert not wrong, wrong[:5]
    copies = faults.stats["late_duplicated"]
    assert copies > 300
    assert stats.discarded_duplicate + stats.discarded_late >= 0.9 * copies, (copies, stats)
    assert ports > 1  # 1500 requests in well under 12 s cannot come from one port's 255 ids


async def test_a_copy_left_unread_in_the_socket_never_answers_the_ids_next_use() -> None:
    """One port, ids held 0.3 s. 255 reads take every id; their copies arrive 20-60 ms later,
    when nobody reads the socket. After the hold the same ids go out again, for other
    addresses: the copies still in the socket must be read and thrown away first."""
    faults = Faults(late_duplicate=1.0, late_duplicate_ms=(20.0, 60.0), seed=3)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        seed_all(sim)
        with blocking(sim, id_reuse_age=0.3, local_ports=1) as client:
            first_round = await asyncio.to_thread(
                lambda: [run(client.read_variable("B", i % 50)) for i in range(255)])
            await wait_until(lambda: faults.stats["late_duplicates_due"] == 255, timeout=10.0)
            await wait_until(lambda: client._robot.ports[0].book.ready_at() <= time.monotonic(),
                             timeout=10.0)  # the hold is over: id 1 may go out again
            second_round = await asyncio.to_thread(
                lambda: [run(client.read_variable("B", 50 + i % 50)) for i in range(255)])
            stats = client.stats
    assert first_round == [state_truth(sim, "B", i % 50) for i in range(255)]
    assert second_round == [state_truth(sim, "B", 50 + i % 50) for i in range(255)]
    assert stats.discarded_duplicate >= 200, stats


async def test_the_first_error_of_a_burst_ends_it_and_releases_every_id() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        with blocking(sim, max_in_flight=4) as client:
            ops = [P.read_status(), P.read_variable(P.VarType.B, 1), P.read_variable(P.VarType.B, 1),
                   P.read_variable(P.VarType.D, 2)]
            sim.faults.error_everything = 1.0
            with pytest.raises(P.ControllerError):
                await asyncio.to_thread(run, client.gather(ops))
            sim.faults.error_everything = 0.0
            assert all(not port.in_flight for port in client._robot.ports)
            status = await asyncio.to_thread(run, client.read_status())  # still usable
    assert isinstance(status, P.Status)


def test_run_refuses_a_coroutine_that_needs_an_event_loop() -> None:
    with pytest.raises(RuntimeError, match="without an event loop"):
        run(asyncio.sleep(0))


BIG = bytes((i * 31 + i // 479) % 256 for i in range(300_000))


async def test_file_transfers_on_the_blocking_driver_move_every_byte(tmp_path: Path) -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("BIG.DAT", BIG)
        (tmp_path / "UP.JBI").write_bytes(sim.state.files.get("HOME.JBI")
                                          or b"/JOB\r\n//NAME UP\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n"
                                             b"//INST\r\n///DATE 2024/05/14 08:30\r\n///ATTR SC,RW\r\n"
                                             b"///GROUP1 RB1\r\nNOP\r\nEND\r\n")
        with blocking(sim, Permissions(writes=True)) as client:
            def transfers():
                listing = run(client.list_files("*.*"))
                data = run(client.read_file("BIG.DAT"))
                path = run(client.download("BIG.DAT", tmp_path))
                stored = run(client.upload(tmp_path / "UP.JBI"))
                run(client.delete("BIG.DAT"))
                status = run(client.read_status())  # the robot port beside it
                return listing, data, path, stored, status
            listing, data, path, stored, status = await asyncio.to_thread(transfers)
        assert "BIG.DAT" in listing and data == BIG and path.read_bytes() == BIG
        assert {p.name for p in tmp_path.iterdir()} == {"UP.JBI", "BIG.DAT"}  # nothing partial
        assert sim.state.files.get(stored.upper()) == (tmp_path / "UP.JBI").read_bytes()
        assert sim.state.files.get("BIG.DAT") is None and isinstance(status, P.Status)


async def test_a_lossy_download_on_the_blocking_driver_repeats_acks_and_is_whole() -> None:
    faults = Faults(loss=0.15, seed=7)
    async with running_sim(SimConfig(motion=False), faults) as sim:
        sim.state.files.put("BIG.DAT", BIG[:100_000])
        with blocking(sim, file_timeout=0.05, block_retries=20, retries=5) as client:
            data = await asyncio.to_thread(run, client.read_file("BIG.DAT"))
            stats = client.stats
    assert data == BIG[:100_000]
    assert faults.stats["lost_request"] + faults.stats["lost_answer"] > 10 and stats.retries > 5


async def test_an_upload_is_refused_on_the_blocking_driver_before_anything_is_sent(tmp_path: Path) -> None:
    (tmp_path / "X.JBI").write_bytes(b"/JOB\r\n")
    async with running_sim(SimConfig(motion=False)) as sim:
        with blocking(sim) as client:
            with pytest.raises(NotPermitted):
                await asyncio.to_thread(run, client.upload(tmp_path / "X.JBI"))
        assert sim.counters.received == 0 and not sim.counters.files
