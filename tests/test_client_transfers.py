"""Bounded, cancellable file transfers (issue 9, item 2) against the simulator on real UDP.

Endless downloads and lists stop at their size limit with memory bounded, a transfer without
progress ends at the stall deadline, a cancelled transfer leaves nothing and the client keeps
working, block retries carry a 1 MiB download through 30 % loss, uploads survive data blocks the
network repeats late, and the load request's answer may carry bit 31.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import random
import tracemalloc
from pathlib import Path

import pytest
from cli_helpers import ThreadedSim
from sim_helpers import running_sim, wait_until

from hses_tui.client import (ClientConfig, HSESClient, Permissions, RepeatedBlockRefused,
                             TransferCancelled, TransferError, TransferTooLarge)
from hses_tui.sim import Faults, SimConfig
from reliability.transfers import RepeatingProxy, job_of

MIB = 1024 * 1024
DATA = random.Random(11).randbytes(200_000)  # 418 blocks of 479 bytes


@contextlib.asynccontextmanager
async def connected(config: SimConfig | None = None, faults: Faults | None = None, *,
                    writes: bool = False, file_port: int | None = None, **client_kw):
    async with running_sim(config or SimConfig(motion=False), faults) as sim:
        host, port = sim.robot_address
        kw = {"timeout": 0.2, "file_timeout": 0.2, "retries": 2, **client_kw}
        client = HSESClient(ClientConfig(host, robot_port=port,
                                         file_port=file_port or sim.file_address[1], **kw),
                            Permissions(writes=writes))
        async with client:
            yield sim, client


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# -- bounds ---------------------------------------------------------------------------------------

async def test_an_endless_download_stops_at_the_limit_with_memory_bounded(tmp_path: Path) -> None:
    cap = 256 * 1024
    async with connected(SimConfig(motion=False, endless_download=True),
                         max_download_size=cap) as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)  # then the same blocks again, and again
        # The transfer modules load when first used (client.py): not inside the measured window.
        assert "BIG.DAT" in await client.list_files("*.DAT")
        listed = sim.counters.received
        tracemalloc.start()
        try:
            with pytest.raises(TransferTooLarge, match="max_download_size") as caught:
                await asyncio.wait_for(client.download("BIG.DAT", tmp_path), 60)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        assert "Nothing was saved" in str(caught.value)
        assert peak < 4 * cap  # the blocks kept, and no more: nothing grows past the limit
        # lock-step: the block past the limit is not ACKed, so the controller stops sending
        acks = sim.counters.received - listed
        assert acks <= cap // 479 + 2
        assert leftovers(tmp_path) == []
        assert (await client.read_status()) is not None  # the client goes on


async def test_an_endless_list_stops_at_the_limit() -> None:
    async with connected(SimConfig(motion=False, endless_list=True),
                         max_list_size=64 * 1024) as (sim, client):
        with pytest.raises(TransferTooLarge, match="max_list_size"):
            await asyncio.wait_for(client.list_files("*.*"), 60)
        sim.sim.config = sim.sim.config.with_(endless_list=False)
        assert "MASTER.JBI" in await client.list_files("*.JBI")


def test_the_default_limits_are_above_a_cmos_image() -> None:
    config = ClientConfig("127.0.0.1")
    assert config.max_download_size == 64 * MIB and config.max_list_size == 4 * MIB
    assert config.transfer_stall > config.file_timeout * (1 + config.block_retries)


async def test_a_transfer_without_progress_ends_at_the_stall_deadline(tmp_path: Path) -> None:
    async with connected(file_timeout=0.05, block_retries=1000,
                         transfer_stall=0.5) as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)

        def cut(done: int, total: int | None) -> None:
            if done >= 10 * 479:
                sim.faults.file_port_silent = True

        with pytest.raises(TransferError, match="transfer_stall"):
            await asyncio.wait_for(client.download("BIG.DAT", tmp_path, cut), 60)
        assert client.stats.retries < 1000  # ended by the deadline, not by running out of repeats
        assert leftovers(tmp_path) == []


# -- cancellation ---------------------------------------------------------------------------------

async def _paced(sim) -> None:
    sim.faults.service_ms = 2  # a controller's pace: the transfer takes a while


async def test_cancelling_the_download_task_cleans_up(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)
        await _paced(sim)
        task = asyncio.ensure_future(client.download("BIG.DAT", tmp_path))
        await wait_until(lambda: sim.counters.received >= 20)
        task.cancel()
        with pytest.raises(asyncio.CancelledError) as caught:
            await task
        assert isinstance(caught.value.args[0], TransferCancelled)  # what became of it
        assert not client.transferring and not client._file._in_flight
        assert leftovers(tmp_path) == []
        sim.faults.service_ms = 0
        assert (await client.read_status()) is not None
        path = await client.download("BIG.DAT", tmp_path)
        assert path.read_bytes() == DATA and leftovers(tmp_path) == ["BIG.DAT"]


async def test_cancel_transfer_ends_a_download_and_an_upload(tmp_path: Path) -> None:
    async with connected(writes=True) as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)
        assert client.cancel_transfer() is False  # nothing under way
        await _paced(sim)

        def cancel_midway(done: int, total: int | None) -> None:
            if done >= 20 * 479:
                client.cancel_transfer("cancelled by the operator (Esc)")

        with pytest.raises(TransferCancelled, match="Esc") as caught:
            await client.download("BIG.DAT", tmp_path, cancel_midway)
        assert not caught.value.outcome_unknown and leftovers(tmp_path) == []
        source = tmp_path.parent / f"{tmp_path.name}-UP.JBI"
        source.write_bytes(job_of(30_000))
        with pytest.raises(TransferCancelled, match="did not store") as caught:
            await client.upload(source, "UP.JBI", cancel_midway)
        assert not caught.value.outcome_unknown and "UP.JBI" not in sim.state.files
        sim.faults.service_ms = 0
        await client.upload(source, "UP.JBI")  # the link keeps working, on the file port too
        assert sim.state.files.get("UP.JBI") == source.read_bytes()


# -- uploads --------------------------------------------------------------------------------------

@pytest.mark.parametrize("mode", ["ignore", "strict"])
async def test_upload_blocks_repeated_late_by_the_network(tmp_path: Path, mode: str) -> None:
    data = job_of(20_000)
    source = tmp_path / "UP.JBI"
    source.write_bytes(data)
    config = SimConfig(motion=False, repeated_block=mode)
    async with running_sim(config, Faults(service_ms=10)) as sim:
        proxy = await RepeatingProxy(sim.file_address, 0.5).start()
        try:
            host, port = sim.robot_address
            client = HSESClient(ClientConfig(host, robot_port=port, file_port=proxy.address[1],
                                             timeout=0.2, file_timeout=0.2),
                                Permissions(writes=True))
            async with client:
                if mode == "ignore":  # the simulator's default
                    await client.upload(source)
                    assert sim.state.files.get("UP.JBI") == data
                else:
                    with pytest.raises(RepeatedBlockRefused,
                                       match="the controller refused a repeated block"):
                        await client.upload(source)
                    assert "UP.JBI" not in sim.state.files
            assert proxy.repeated > 0
        finally:
            proxy.close()


@pytest.mark.parametrize("block", [0, 0x8000_0000])
async def test_the_load_answer_may_carry_bit_31(tmp_path: Path, block: int, caplog) -> None:
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(3_000))
    async with connected(SimConfig(motion=False, load_answer_block=block), writes=True,
                         file_timeout=0.1, block_retries=1) as (sim, client):
        with caplog.at_level(logging.INFO, logger="hses_tui.client.blocks"):
            await client.upload(source)
        assert sim.state.files.get("UP.JBI") == source.read_bytes()
        assert f"answered with block 0x{block:08X}" in caplog.text


async def test_the_stall_deadline_does_not_cut_a_cmos_backups_first_wait(tmp_path: Path) -> None:
    from hses_tui.client import Unreachable

    async with connected(None, Faults(file_port_silent=True), file_timeout=0.05,
                         transfer_stall=0.2) as (sim, client):
        with pytest.raises(Unreachable, match="no answer"):
            await client.download_cmos_backup(tmp_path, None, False, first_block_timeout=0.5)
        assert sim.faults.stats["silent_drop"] == 1  # asked once, never restarted
        assert leftovers(tmp_path) == []


async def test_cancelling_after_the_last_upload_block_went_out_is_outcome_unknown(
        tmp_path: Path) -> None:
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(5_000))
    async with connected(writes=True) as (sim, client):
        last = len(source.read_bytes()) % 479 or 479
        outcomes: list[bool] = []

        def cancel_at_the_last_block(done: int, total: int | None) -> None:
            if total is not None and done == total - last:  # the last block was just sent
                outcomes.append(client.cancel_transfer())
            elif done == total:
                outcomes.append(client.cancel_transfer())  # too late: it is complete

        with pytest.raises(TransferCancelled, match="may or may not have stored") as caught:
            await client.upload(source, progress=cancel_at_the_last_block)
        assert caught.value.outcome_unknown and outcomes == [True]
        await wait_until(lambda: "UP.JBI" in sim.state.files)  # it was: hence "unknown"
        outcomes.clear()
        await client.upload(source, "UP2.JBI", progress=lambda d, t: outcomes.append(
            client.cancel_transfer()) if d == t else None)
        assert outcomes == [False] and sim.state.files.get("UP2.JBI") == source.read_bytes()


# -- the lock-step followed from the reader callback (transport.Port._follow, benchmark 4) ----------

@contextlib.asynccontextmanager
async def on_its_own_thread(**client_kw):
    """A simulator served from a thread of its own, which can answer while this loop's reader
    callback waits for the next block (the benchmark's simulator is a process of its own)."""
    sim = ThreadedSim(SimConfig(motion=False))
    try:
        running = sim.running
        client = HSESClient(ClientConfig("127.0.0.1", robot_port=running.robot_address[1],
                                         file_port=running.file_address[1], timeout=0.5,
                                         file_timeout=0.5, **client_kw), Permissions(writes=True))
        async with client:
            yield sim, client
    finally:
        sim.close()


def generous_follow(monkeypatch) -> None:
    """Generous follow bounds: on a loaded machine the simulator's thread may wait for a core a while."""
    from hses_tui.client import transport

    monkeypatch.setattr(transport, "_FOLLOW_WAIT_S", 2.0, raising=False)
    monkeypatch.setattr(transport, "_FOLLOW_BUDGET_S", 60.0, raising=False)


def count_reader_callbacks(monkeypatch) -> list[int]:
    """How many times the loop called a port's reader callback (a pass of the loop each)."""
    from hses_tui.client import transport

    calls = [0]
    original = transport.Port._on_readable

    def counted(self) -> None:
        calls[0] += 1
        original(self)

    monkeypatch.setattr(transport.Port, "_on_readable", counted)
    return calls


async def test_a_transfers_blocks_come_in_one_reader_callback_not_one_loop_pass_each(
        tmp_path: Path, monkeypatch) -> None:
    generous_follow(monkeypatch)
    calls = count_reader_callbacks(monkeypatch)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(100_000))
    async with on_its_own_thread() as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)
        calls[0] = 0
        assert await client.read_file("BIG.DAT") == DATA  # 418 blocks, each ACKed
        download = calls[0]
        calls[0] = 0
        await client.upload(source)  # 210 blocks, each answered
        upload = calls[0]
        assert sim.state.files.get("UP.JBI") == source.read_bytes()
        calls[0] = 0
        for _ in range(20):  # small files, one after another: the next one is followed too
            assert await client.read_file("MASTER.JBI") == sim.state.files.get("MASTER.JBI")
        small = calls[0]
        received = sim.counters.received
    # Before: one callback (one pass of the loop) per block, 418 and 210 and 20.
    assert download <= 3 and upload <= 3 and small <= 3, (download, upload, small)
    assert received > 418 + 210 + 20


async def test_a_followed_transfers_answers_reach_it_without_the_exchanges_hop(
        tmp_path: Path, monkeypatch) -> None:
    from hses_tui.client import transport

    generous_follow(monkeypatch)
    hops = {"_dispatch": 0, "_deliver": 0}
    for owner, name in ((transport.Port, "_dispatch"), (transport.Exchange, "_deliver")):
        original = getattr(owner, name)

        def counted(self, *args, _original=original, _name=name):
            hops[_name] += 1
            return _original(self, *args)

        monkeypatch.setattr(owner, name, counted)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(100_000))
    async with on_its_own_thread() as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)
        assert await client.read_file("BIG.DAT") == DATA  # 418 blocks, each ACKed
        await client.upload(source)  # 210 blocks, each answered
        assert sim.state.files.get("UP.JBI") == source.read_bytes()
        stats = client.stats
        assert stats.discarded_late == stats.discarded_duplicate == stats.discarded_foreign == 0
    # Every datagram still sorted (Port._sort); inside the follow the transfer's own answers go
    # to it directly. Before: one _dispatch and one _deliver per datagram, 629 each. Now only the
    # datagrams a reader callback takes before its follow (one or two a callback).
    assert hops["_dispatch"] <= 8 and hops["_deliver"] <= 8, hops


async def test_a_controller_that_does_not_answer_in_the_wait_is_followed_less_and_less(
        monkeypatch) -> None:
    calls = count_reader_callbacks(monkeypatch)
    # The simulator on this very loop cannot answer while the callback waits: every wait sees
    # nothing, and the waits back off (doubling the blocks taken through the loop in between).
    async with connected() as (sim, client):
        sim.state.files.put("BIG.DAT", DATA)
        calls[0] = 0
        assert await client.read_file("BIG.DAT") == DATA
        missed = sum(port.missed for port in client._file.ports)
    assert calls[0] >= 418  # every block through the loop
    assert 1 <= missed <= 10  # 1, 3, 6, 11, 20, ... 264: 9 waits for 418 blocks, not 418


async def test_robot_port_reads_go_on_during_a_followed_transfer() -> None:
    async with on_its_own_thread(max_download_size=8 * MIB) as (sim, client):
        big = random.Random(3).randbytes(4 * MIB)  # 8,757 blocks: a while, even at full speed
        sim.state.files.put("HUGE.DAT", big)
        task = asyncio.ensure_future(client.read_file("HUGE.DAT"))
        await wait_until(lambda: client.transferring)
        for _ in range(5):
            assert (await client.read_status()) is not None
        assert client.transferring  # the reads came between the blocks, not after the transfer
        assert await task == big


async def test_small_files_one_after_another_arm_no_timer_each(monkeypatch) -> None:
    async with connected() as (sim, client):
        expected = sim.state.files.get("MASTER.JBI")
        assert await client.read_file("MASTER.JBI") == expected
        loop = asyncio.get_running_loop()
        armed = [0]
        for name in ("call_later", "call_at"):
            original = getattr(loop, name)

            def counted(*args, _original=original, **kwargs):
                armed[0] += 1
                return _original(*args, **kwargs)

            monkeypatch.setattr(loop, name, counted)
        for _ in range(50):
            assert await client.read_file("MASTER.JBI") == expected
        # Before: a timer per transfer (call_later, a heap push, a cancel): 50.
        assert armed[0] <= 5, armed[0]


def count_awaited_outcomes(monkeypatch) -> list[int]:
    """How many times a task waited on a transfer's outcome (each a wake-up of the task later)."""
    from hses_tui.client import waiter

    calls = [0]
    original = waiter.Waiter.add_done_callback

    def counted(self, fn, *, context=None) -> None:
        calls[0] += 1
        original(self, fn, context=context)

    monkeypatch.setattr(waiter.Waiter, "add_done_callback", counted)
    return calls


async def test_small_files_in_a_follow_are_done_in_the_task_with_no_wake_up_each(
        tmp_path: Path, monkeypatch) -> None:
    generous_follow(monkeypatch)
    source = tmp_path / "UP.JBI"
    source.write_bytes(job_of(300))
    async with on_its_own_thread() as (sim, client):
        expected = sim.state.files.get("MASTER.JBI")
        awaited = count_awaited_outcomes(monkeypatch)
        callbacks = count_reader_callbacks(monkeypatch)
        for n in range(20):
            assert await client.read_file("MASTER.JBI") == expected
            assert await client.upload(source, f"UP{n:02d}.JBI") == f"UP{n:02d}.JBI"
        assert all(sim.state.files.get(f"UP{n:02d}.JBI") == source.read_bytes() for n in range(20))
        stats = client.stats
        assert stats.discarded_late == stats.discarded_duplicate == stats.discarded_foreign == 0
    # Before: each file's outcome awaited, its task woken by the answer's callback: 40. Now the
    # files after the first are read by the task itself inside the reader callback's follow.
    assert awaited[0] <= 3 and callbacks[0] <= 3, (awaited[0], callbacks[0])


async def test_robot_port_reads_go_on_during_small_files_followed_in_the_task() -> None:
    # The default bounds: the task reads its files inside the follow's 2 ms at most, then the
    # loop has its turn (HOLD and the screen wait no longer than that).
    async with on_its_own_thread() as (sim, client):
        expected = sim.state.files.get("MASTER.JBI")
        done = asyncio.Event()
        reads = [0]

        async def poll() -> None:
            while not done.is_set():
                assert (await client.read_status()) is not None
                reads[0] += 1

        poller = asyncio.ensure_future(poll())
        await wait_until(lambda: reads[0] >= 1)
        before = reads[0]
        for _ in range(300):
            assert await client.read_file("MASTER.JBI") == expected
        during = reads[0] - before
        done.set()
        await poller
    assert during >= 2, during  # the reads came between the files, not after them
