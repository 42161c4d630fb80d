"""File transfers on the blocking driver keep the transfers' rules (client/blocks.py).

There a transfer reads its port with the progress check as the reads' deadline instead of a
timer (``_Transfer._run_blocking``): what is checked here is that the same rules hold as on the
asyncio client (tests/test_client_transfers.py, tests/test_client_files.py): repeats only as
configured, the stall limit, a download that gets nothing asks again with a new id, an upload is
never restarted, a cancel from the progress callback leaves nothing. Real UDP on loopback; the
simulator serves from the test's loop, the blocking client runs in a worker thread.
"""

from __future__ import annotations

import asyncio
import random
import time
from pathlib import Path

import pytest

from hses_tui.client import (ClientConfig, LocalFileError, Permissions, TransferCancelled,
                             TransferError, Unreachable)
from hses_tui.client.blocking import BlockingClient, run
from hses_tui.sim import SimConfig

from sim_helpers import LOOPBACK, running_sim

DATA = random.Random(12).randbytes(100_000)  # 209 blocks


def blocking(sim, **config) -> BlockingClient:
    config.setdefault("timeout", 0.2)
    return BlockingClient(ClientConfig(LOOPBACK, robot_port=sim.robot_address[1],
                                       file_port=sim.file_address[1], **config),
                          Permissions(writes=True))


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


async def test_a_download_without_progress_ends_at_the_stall_deadline(tmp_path: Path) -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("BIG.DAT", DATA)

        def cut(done: int, total: int | None) -> None:
            if done >= 10 * 479:
                sim.faults.file_port_silent = True

        with blocking(sim, file_timeout=0.05, block_retries=1000, transfer_stall=0.5) as client:
            with pytest.raises(TransferError, match="transfer_stall"):
                await asyncio.to_thread(run, client.download("BIG.DAT", tmp_path, cut))
            stats = client.stats
    assert 3 < stats.retries < 1000  # ACKs repeated, then ended by the deadline, not the repeats
    assert leftovers(tmp_path) == []


async def test_a_download_stopped_midway_repeats_its_ack_as_configured(tmp_path: Path) -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("BIG.DAT", DATA)

        def cut(done: int, total: int | None) -> None:
            if done >= 5 * 479:
                sim.faults.file_port_silent = True

        with blocking(sim, file_timeout=0.05, block_retries=3) as client:
            with pytest.raises(TransferError, match="stopped sending"):
                await asyncio.to_thread(run, client.download("BIG.DAT", tmp_path, cut))
    assert sim.faults.stats["silent_drop"] == 1 + 3  # the last ACK, then 3 repeats, nothing else
    assert leftovers(tmp_path) == []


async def test_a_download_that_gets_nothing_asks_again_then_is_unreachable() -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.faults.file_port_silent = True
        with blocking(sim, file_timeout=0.05, retries=2) as client:
            with pytest.raises(Unreachable, match="3 attempt"):
                await asyncio.to_thread(run, client.read_file("MASTER.JBI"))
            stats = client.stats
    assert sim.faults.stats["silent_drop"] == 3  # three requests, each with its own id, no ACK
    assert stats.retries == 2


async def test_an_upload_stalled_midway_is_not_restarted(tmp_path: Path) -> None:
    source = tmp_path / "BIG.DAT"
    source.write_bytes(DATA)
    async with running_sim(SimConfig(motion=False)) as sim:

        def cut(done: int, total: int | None) -> None:
            if done >= 3 * 479:
                sim.faults.file_port_silent = True

        with blocking(sim, file_timeout=0.05, block_retries=2) as client:
            with pytest.raises(TransferError) as caught:
                await asyncio.to_thread(run, client.upload(source, progress=cut))
    assert not caught.value.outcome_unknown and "not stored" in str(caught.value)
    assert sim.faults.stats["silent_drop"] == 1 + 2  # one block and its repeats: never a new request
    assert "BIG.DAT" not in sim.state.files


async def test_a_cancel_from_the_progress_callback_leaves_nothing(tmp_path: Path) -> None:
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("BIG.DAT", DATA)
        with blocking(sim) as client:
            def cancel(done: int, total: int | None) -> None:
                if done >= 20 * 479:
                    client.cancel_transfer("cancelled by the operator")

            def both() -> tuple[BaseException, bytes]:
                with pytest.raises(TransferCancelled) as caught:
                    run(client.download("BIG.DAT", tmp_path, cancel))
                return caught.value, run(client.read_file("BIG.DAT"))  # the client goes on

            error, again = await asyncio.to_thread(both)
            assert not client.transferring
    assert "Nothing was saved" in str(error) and again == DATA
    assert leftovers(tmp_path) == []


async def test_a_ctrl_c_in_a_download_retires_its_id_as_a_cancel_does(tmp_path: Path) -> None:
    """A KeyboardInterrupt (the CLI's Ctrl-C) in the read of block 5: nothing is saved, and the
    block already on its way is counted late (the id retired, as after a cancel), never taken."""
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.files.put("BIG.DAT", DATA)
        with blocking(sim) as client:
            def interrupted() -> BaseException:
                reads = 0

                def ctrl_c_at_block_5() -> None:
                    nonlocal reads
                    reads += 1
                    if reads == 5:
                        raise KeyboardInterrupt

                client._file.interrupt = ctrl_c_at_block_5
                with pytest.raises(KeyboardInterrupt) as caught:
                    run(client.download("BIG.DAT", tmp_path))
                client._file.interrupt = None
                # Block 5 (sent after ACK 4) comes to a closed exchange: one blocking read.
                assert client._file.ports[0].receive_one(time.monotonic() + 5.0)
                return caught.value

            error = await asyncio.to_thread(interrupted)
            stats = client.stats
            assert not client.transferring
    assert "interrupted. Nothing was saved" in str(error.args[0])
    assert stats.discarded_late >= 1 and stats.discarded_duplicate == 0
    assert leftovers(tmp_path) == []


async def test_an_upload_reads_its_source_whole_or_sends_nothing(tmp_path: Path) -> None:
    """The local file is read whole before anything is sent: an empty one is one empty block,
    a folder given as the source is a clear error with nothing sent."""
    (tmp_path / "EMPTY.DAT").write_bytes(b"")
    (tmp_path / "TWO.DAT").write_bytes(DATA)
    async with running_sim(SimConfig(motion=False)) as sim:
        with blocking(sim) as client:
            def both() -> BaseException:
                run(client.upload(tmp_path / "EMPTY.DAT"))
                run(client.upload(str(tmp_path / "TWO.DAT")))
                sent = client.stats.sent
                with pytest.raises(LocalFileError, match="cannot read") as caught:
                    run(client.upload(tmp_path, "DIR.DAT"))
                assert client.stats.sent == sent
                return caught.value

            error = await asyncio.to_thread(both)
        assert sim.state.files.get("EMPTY.DAT") == b""
        assert sim.state.files.get("TWO.DAT") == DATA
        assert "DIR.DAT" not in sim.state.files
    assert "Nothing was written" in str(error)


async def test_small_transfers_take_their_answers_without_the_ports_per_datagram_hops(
        tmp_path: Path) -> None:
    """A blocking transfer reads its port itself and hands its own answers to the transfer
    (``_Transfer._run_blocking``): no ``receive_one`` and no exchange ``_deliver`` per answer
    (two Python calls per datagram that a small file paid twice: issue 14). Every datagram is
    still sorted (``Port._sort``) and the files arrive whole."""
    from hses_tui.client import blocking as B
    from hses_tui.client import transport as T

    for i in range(10):
        (tmp_path / f"U{i}.JBI").write_bytes(b"/JOB\r\n//NAME U%d\r\nNOP\r\nEND\r\n" % i)
    calls = {"receive_one": 0, "_deliver": 0, "_sort": 0}

    def noted(done: int, total: int | None) -> None:
        pass

    def counting(cls, name):
        original = getattr(cls, name)

        def counted(self, *args, **kwargs):
            calls[name] += 1
            return original(self, *args, **kwargs)
        return original, counted

    patched = [(B._BlockingPort, "receive_one"), (B._BlockingExchange, "_deliver"),
               (T.Port, "_sort")]
    async with running_sim(SimConfig(motion=False)) as sim:
        for i in range(10):
            sim.state.files.put(f"J{i}.JBI", b"J%d" % i * 50)
        with blocking(sim) as client:
            def transfers() -> list[bytes]:
                originals = []
                for cls, name in patched:
                    original, counted = counting(cls, name)
                    originals.append((cls, name, original))
                    setattr(cls, name, counted)
                try:
                    # With a progress callback: the general transfer (without one, a file of one
                    # block is client/oneblock.py's, tests/test_oneblock.py).
                    for i in range(10):
                        run(client.upload(tmp_path / f"U{i}.JBI", f"K{i}.JBI", noted))
                    return [run(client.read_file(f"J{i}.JBI", noted)) for i in range(10)]
                finally:
                    for cls, name, original in originals:
                        setattr(cls, name, original)

            downloaded = await asyncio.to_thread(transfers)
        for i in range(10):
            assert sim.state.files.get(f"K{i}.JBI") == (tmp_path / f"U{i}.JBI").read_bytes()
    assert downloaded == [b"J%d" % i * 50 for i in range(10)]
    assert calls["_sort"] >= 30  # 2 answers per upload, 1 per download: each one sorted
    assert calls["receive_one"] == 0 and calls["_deliver"] == 0, calls


@pytest.mark.parametrize("size, datagrams", [(0, 2), (1, 2), (479, 2), (480, 3), (958, 3), (959, 4)])
async def test_an_upload_is_cut_into_blocks_of_max_data(tmp_path: Path, size: int,
                                                        datagrams: int) -> None:
    """One block up to MAX_DATA (479 bytes, §9.3) with bit 31 on it, then a block per 479 bytes:
    the request and that many data blocks leave, and the controller stores the bytes."""
    from hses_tui.protocol.framing import MAX_DATA
    assert MAX_DATA == 479
    data = random.Random(size).randbytes(size)
    (tmp_path / "S.DAT").write_bytes(data)
    async with running_sim(SimConfig(motion=False)) as sim:
        with blocking(sim) as client:
            await asyncio.to_thread(run, client.upload(tmp_path / "S.DAT"))
            sent = client.stats.sent
        assert sim.state.files.get("S.DAT") == data
    assert sent == datagrams
