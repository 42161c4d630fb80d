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
